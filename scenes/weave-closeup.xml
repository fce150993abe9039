<?xml version="1.0" encoding="utf-8"?>
<!-- The weave up close (docs/weave.md): a 3/1 twill draped over a bump, seen from just
     above its near edge, so that the bottom of the image spans about ten threads and the
     far edge a few hundred. Near the camera the threads are resolved one by one (the
     point model under a small pixel footprint); far away a pixel covers whole repeats and
     the cloth is exactly the far-field BSDF. World up is +z. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="fabric" value="assets/twill-closeup.toml"/>

    <integrator type="path"><integer name="max_depth" value="4"/></integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0.5, -19.7, 0.35" target="0.45, -18.7, 0.245" up="0, 0, 1"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="480"/><integer name="height" value="320"/></film>
    </sensor>

    <shape type="weft_drape">
        <float name="size" value="40"/>
        <float name="height" value="2.5"/>
        <integer name="resolution" value="128"/>
        <bsdf type="microcylinder">
            <string name="fabric" value="$fabric"/>
            <float name="rotation" value="0"/>
        </bsdf>
    </shape>

    <emitter type="directional">
        <vector name="direction" value="0.4, -0.35, -0.85"/>
        <rgb name="irradiance" value="4"/>
    </emitter>
    <emitter type="constant"><rgb name="radiance" value="0.05"/></emitter>
</scene>
