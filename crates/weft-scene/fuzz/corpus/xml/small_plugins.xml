<scene version="3.0.0">
  <default name="r" value="0.5"/>
  <bsdf type="conductor" id="m"><string name="material" value="Au"/></bsdf>
  <texture type="checkerboard" id="t"/>
  <shape type="sphere"><float name="radius" value="$r"/><ref id="m"/></shape>
  <shape type="disk"><bsdf type="diffuse"><ref name="reflectance" id="t"/></bsdf></shape>
  <shape type="cylinder"><point name="p1" x="0" y="1" z="0"/><bsdf type="plastic"/></shape>
  <shape type="ply"><string name="filename" value="assets/floor.ply"/><boolean name="face_normals" value="true"/></shape>
  <emitter type="point"><point name="position" value="0, 0, 3"/></emitter>
  <emitter type="directional"><vector name="direction" value="0, 0, -1"/></emitter>
  <sensor type="orthographic"><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <integrator type="weft_debug"><string name="output" value="normal"/></integrator>
</scene>
