<?xml version="1.0" encoding="utf-8"?>
<!-- The Cornell box in Mitsuba's own conventions: y up, the camera on +z looking down -z,
     walls as [-1, 1]^2 rectangles turned into place, a small area light under the
     ceiling. A red wall on the left, a green one on the right: a test checks the image
     is not mirrored. Renders in Mitsuba 3 too (weft-specific plugins: none). -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="256"/>

    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="39.3077"/>
        <transform name="to_world">
            <lookat origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <bsdf type="twosided" id="white"><bsdf type="diffuse"><rgb name="reflectance" value="0.725, 0.71, 0.68"/></bsdf></bsdf>
    <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.63, 0.065, 0.05"/></bsdf>
    <bsdf type="diffuse" id="green"><rgb name="reflectance" value="0.14, 0.45, 0.091"/></bsdf>

    <shape type="rectangle"> <!-- floor -->
        <transform name="to_world"><rotate x="1" angle="-90"/><translate y="-1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle"> <!-- ceiling -->
        <transform name="to_world"><rotate x="1" angle="90"/><translate y="1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle"> <!-- back wall -->
        <transform name="to_world"><translate z="-1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle"> <!-- left wall, red -->
        <transform name="to_world"><rotate y="1" angle="90"/><translate x="-1"/></transform>
        <ref id="red"/>
    </shape>
    <shape type="rectangle"> <!-- right wall, green -->
        <transform name="to_world"><rotate y="1" angle="-90"/><translate x="1"/></transform>
        <ref id="green"/>
    </shape>

    <shape type="cube"> <!-- tall box -->
        <transform name="to_world">
            <scale x="0.3" y="0.6" z="0.3"/><rotate y="1" angle="20"/><translate x="-0.35" y="-0.4" z="-0.3"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="sphere"> <!-- a glass ball -->
        <point name="center" x="0.4" y="-0.65" z="0.25"/>
        <float name="radius" value="0.35"/>
        <bsdf type="dielectric"><string name="int_ior" value="bk7"/></bsdf>
    </shape>

    <shape type="rectangle"> <!-- the light, facing down -->
        <transform name="to_world"><scale value="0.25"/><rotate x="1" angle="90"/><translate y="0.99"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="17, 12, 4"/></emitter>
    </shape>
</scene>
