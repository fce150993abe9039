<?xml version="1.0" encoding="utf-8"?>
<!-- A satin cushion and a satin sheet standing behind it, seen from its back: the cloth's
     front is polyester satin charmeuse, its back the duller back face of the same fabric
     (microcylinder's `back`). World up is +z. -->
<scene version="3.0.0">
    <default name="spp" value="32"/>

    <integrator type="path"><integer name="max_depth" value="6"/></integrator>

    <sensor type="perspective">
        <float name="fov" value="35"/>
        <transform name="to_world"><lookat origin="0, -5, 3" target="0, 0, 0.3" up="0, 0, 1"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="480"/><integer name="height" value="320"/></film>
    </sensor>

    <bsdf type="microcylinder" id="satin">
        <string name="preset" value="polyester-satin-charmeuse"/>
        <string name="back" value="polyester-satin-charmeuse-back"/>
        <!-- A deep red front; the back keeps its preset colour but is made a little rougher. -->
        <rgb name="warp.albedo" value="0.6, 0.05, 0.08"/>
        <float name="back.warp.gamma_s" value="14"/>
        <float name="rotation" value="20"/>
    </bsdf>

    <shape type="weft_cushion">
        <float name="size" value="2"/>
        <float name="thickness" value="0.6"/>
        <integer name="resolution" value="48"/>
        <transform name="to_world"><rotate z="1" angle="15"/><translate z="0.3"/></transform>
        <ref id="satin"/>
    </shape>

    <!-- The sheet faces away from the camera (+y): we see its back fabric. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="1.6" y="1"/><rotate x="1" angle="-80"/><translate y="1.8" z="1"/>
        </transform>
        <ref id="satin"/>
    </shape>

    <shape type="rectangle"> <!-- a checkered floor -->
        <transform name="to_world"><scale value="8"/></transform>
        <bsdf type="diffuse">
            <texture name="reflectance" type="checkerboard">
                <rgb name="color0" value="0.5"/><rgb name="color1" value="0.25"/>
                <transform name="to_uv"><scale value="8"/></transform>
            </texture>
        </bsdf>
    </shape>

    <emitter type="spot">
        <transform name="to_world"><lookat origin="-3, -3, 5" target="0, 0, 0" up="0, 0, 1"/></transform>
        <rgb name="intensity" value="60"/>
        <float name="cutoff_angle" value="35"/>
    </emitter>
    <emitter type="constant"><rgb name="radiance" value="0.15"/></emitter>
</scene>
