<?xml version="1.0" encoding="utf-8"?>
<!-- Velvet under an environment map: a velvet drape and a velvet pillow (an OBJ without
     normals or uvs) on a PLY floor, lit only by a small studio environment
     (assets/studio.hdr, made by assets/make_assets.py). The map is in Mitsuba's layout
     (+y up); the rotation stands it up in this z-up world. -->
<scene version="3.0.0">
    <default name="spp" value="32"/>

    <integrator type="path"><integer name="max_depth" value="6"/></integrator>

    <sensor type="thinlens">
        <float name="fov" value="30"/>
        <float name="aperture_radius" value="0.02"/>
        <float name="focus_distance" value="6"/>
        <transform name="to_world"><lookat origin="0, -5.5, 2.6" target="0, 0, 0.3" up="0, 0, 1"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="480"/><integer name="height" value="320"/></film>
    </sensor>

    <shape type="weft_drape">
        <float name="size" value="2.2"/>
        <float name="height" value="0.9"/>
        <integer name="resolution" value="64"/>
        <transform name="to_world"><translate x="-1.1"/></transform>
        <bsdf type="microcylinder">
            <string name="preset" value="velvet"/>
            <!-- A two-tone velvet: the pile's albedo from a checkerboard. -->
            <texture name="warp.albedo" type="checkerboard">
                <rgb name="color0" value="0.4, 0.05, 0.3"/>
                <rgb name="color1" value="0.1, 0.05, 0.45"/>
                <transform name="to_uv"><scale value="4"/></transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="obj">
        <string name="filename" value="assets/pillow.obj"/>
        <!-- uv as written in the file (Mitsuba flips an OBJ's v by default) -->
        <boolean name="flip_tex_coords" value="false"/>
        <transform name="to_world"><scale value="0.8"/><rotate z="1" angle="-20"/><translate x="1.2" y="0.2"/></transform>
        <bsdf type="twosided">
            <bsdf type="microcylinder"><string name="preset" value="velvet"/><float name="rotation" value="45"/></bsdf>
        </bsdf>
    </shape>

    <shape type="ply">
        <string name="filename" value="assets/floor.ply"/>
        <bsdf type="roughconductor">
            <string name="material" value="Cu"/>
            <float name="alpha" value="0.3"/>
        </bsdf>
    </shape>

    <emitter type="envmap">
        <string name="filename" value="assets/studio.hdr"/>
        <float name="scale" value="1.5"/>
        <transform name="to_world"><rotate x="1" angle="90"/></transform>
    </emitter>
</scene>
