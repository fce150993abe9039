//! The line `weft render` prints after loading a scene: its triangles stored once, its
//! instances, and the time of every tree built (the groups' and the instances' too).

mod common;

use common::{scratch, weft};

#[test]
fn the_summary_counts_instances_and_stored_triangles() {
    let dir = scratch("scene-summary");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("placed.xml");
    // A rectangle (2 triangles) in a group placed three times, and a floor of its own.
    let place = |x: f32| {
        format!(
            r#"<shape type="instance"><ref id="g"/><transform name="to_world"><translate x="{x}"/></transform></shape>"#
        )
    };
    std::fs::write(
        &scene,
        format!(
            r#"<scene version="3.0.0">
<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="3"/></film></sensor>
<emitter type="constant"/>
<shape type="shapegroup" id="g"><shape type="rectangle"/></shape>
{}{}{}
<shape type="rectangle"><transform name="to_world"><translate z="-2"/></transform></shape>
</scene>"#,
            place(-2.0),
            place(0.0),
            place(2.0)
        ),
    )
    .unwrap();
    let out = dir.join("placed.png");
    let run = weft(
        &[
            "render",
            scene.to_str().unwrap(),
            "--spp",
            "1",
            "-o",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    assert!(
        run.stderr.contains("4 triangles, 3 instances (BVH "),
        "the group's 2 triangles once and the floor's 2: {}",
        run.stderr
    );
}
