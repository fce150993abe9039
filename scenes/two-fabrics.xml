<?xml version="1.0" encoding="utf-8"?>
<!-- Two fabrics under an area light and an environment map, in plugins that weft and
     Mitsuba 3 (with weft.mitsuba.register()) both read, so the same file renders in both:
     a red satin and a velvet as tilted rectangles (uvs, hence thread directions, the same
     in both renderers), a grey floor, a rectangular area light and assets/studio.hdr.
     World up is +z. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="256"/>

    <integrator type="path"><integer name="max_depth" value="5"/></integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, -4.5, 2.2" target="0, 0, 0.5" up="0, 0, 1"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <shape type="rectangle"> <!-- satin, leaning back, its warp turned 30 degrees -->
        <transform name="to_world"><scale x="0.8" y="0.8"/><rotate x="1" angle="50"/><translate x="-0.9" z="0.7"/></transform>
        <bsdf type="microcylinder">
            <string name="preset" value="polyester-satin-charmeuse"/>
            <rgb name="warp.albedo" value="0.6, 0.05, 0.08"/>
            <float name="rotation" value="30"/>
        </bsdf>
    </shape>

    <shape type="rectangle"> <!-- velvet, leaning the other way -->
        <transform name="to_world"><scale x="0.8" y="0.8"/><rotate x="1" angle="70"/><rotate z="1" angle="-20"/><translate x="0.9" z="0.8"/></transform>
        <bsdf type="microcylinder">
            <string name="preset" value="velvet"/>
            <float name="weft.gamma_s" value="10"/>
        </bsdf>
    </shape>

    <shape type="rectangle"> <!-- floor -->
        <transform name="to_world"><scale value="6"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.4"/></bsdf>
    </shape>

    <shape type="rectangle"> <!-- area light above, facing down -->
        <transform name="to_world"><scale value="0.7"/><rotate x="1" angle="180"/><translate x="-0.5" y="-1.5" z="3.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="12"/></emitter>
    </shape>

    <emitter type="envmap">
        <string name="filename" value="assets/studio.hdr"/>
        <float name="scale" value="0.8"/>
        <transform name="to_world"><rotate x="1" angle="90"/></transform>
    </emitter>
</scene>
