<?xml version="1.0" encoding="utf-8"?>
<!-- weft's built-in default scene (crates/weft-render/src/default_scene.rs) as a scene
     file: the six fabric presets of the spec on identical drapes, a dark floor, a square
     key light and a procedural sky. `weft render scenes/default.xml` renders the same
     image as `weft render` (a test checks it bit for bit). World up is +z. -->
<scene version="3.0.0">
    <default name="spp" value="32"/>
    <default name="width" value="960"/>
    <default name="height" value="540"/>

    <!-- Mitsuba counts the camera segment: max_depth 7 is weft's 6 bounces. -->
    <integrator type="path">
        <integer name="max_depth" value="7"/>
        <integer name="rr_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="0, -5.6, 4.6" target="0, 0.25, 0" up="0, 0, 1"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$width"/>
            <integer name="height" value="$height"/>
            <rfilter type="gaussian">
                <float name="stddev" value="0.5"/>
                <float name="radius" value="1.5"/>
            </rfilter>
        </film>
    </sensor>

    <!-- Six drapes in a 3 x 2 grid, 2.1 apart, each turned 30 degrees about z. The back
         row is at y = 1.0999999, the f32 value of the code's 2.1 - 1.0 (1.1 rounds differently). -->
    <shape type="weft_drape">
        <float name="size" value="1.9"/><float name="height" value="0.8"/><integer name="resolution" value="96"/>
        <transform name="to_world"><rotate z="1" angle="30"/><translate x="-2.1" y="-1"/></transform>
        <bsdf type="microcylinder"><string name="preset" value="linen-plain"/></bsdf>
    </shape>
    <shape type="weft_drape">
        <float name="size" value="1.9"/><float name="height" value="0.8"/><integer name="resolution" value="96"/>
        <transform name="to_world"><rotate z="1" angle="30"/><translate x="0" y="-1"/></transform>
        <bsdf type="microcylinder"><string name="preset" value="silk-crepe-de-chine"/></bsdf>
    </shape>
    <shape type="weft_drape">
        <float name="size" value="1.9"/><float name="height" value="0.8"/><integer name="resolution" value="96"/>
        <transform name="to_world"><rotate z="1" angle="30"/><translate x="2.1" y="-1"/></transform>
        <bsdf type="microcylinder"><string name="preset" value="polyester-satin-charmeuse"/></bsdf>
    </shape>
    <shape type="weft_drape">
        <float name="size" value="1.9"/><float name="height" value="0.8"/><integer name="resolution" value="96"/>
        <transform name="to_world"><rotate z="1" angle="30"/><translate x="-2.1" y="1.0999999"/></transform>
        <bsdf type="microcylinder"><string name="preset" value="polyester-satin-charmeuse-back"/></bsdf>
    </shape>
    <shape type="weft_drape">
        <float name="size" value="1.9"/><float name="height" value="0.8"/><integer name="resolution" value="96"/>
        <transform name="to_world"><rotate z="1" angle="30"/><translate x="0" y="1.0999999"/></transform>
        <bsdf type="microcylinder"><string name="preset" value="silk-shot"/></bsdf>
    </shape>
    <shape type="weft_drape">
        <float name="size" value="1.9"/><float name="height" value="0.8"/><integer name="resolution" value="96"/>
        <transform name="to_world"><rotate z="1" angle="30"/><translate x="2.1" y="1.0999999"/></transform>
        <bsdf type="microcylinder"><string name="preset" value="velvet"/></bsdf>
    </shape>

    <!-- A dark 12 x 12 floor just below the cloths (Mitsuba's rectangle is [-1, 1]^2). -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="6"/><translate z="-0.01"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.08"/></bsdf>
    </shape>

    <!-- The key light: a 1.5 x 1.5 square at (-3, -4, 5) facing (0, 0.5, 0). -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.75"/>
            <!-- The rotation taking +z to the direction from the light to the target, as the
                 code's rotation_to (a look-at would twist the square differently). -->
            <matrix value="0.4834326 -0.77485114 0.40730652 -3
                           -0.77485114 -0.16227674 0.6109598 -4
                           -0.40730652 -0.6109598 -0.6788442 5
                           0 0 0 1"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="40, 38, 36"/></emitter>
    </shape>

    <!-- The sky: blue gradient, dark ground, the sun behind and to the right. -->
    <emitter type="weft_sky">
        <vector name="sun" x="0.5" y="0.8" z="0.35"/>
        <integer name="width" value="256"/>
        <integer name="height" value="128"/>
    </emitter>
</scene>
