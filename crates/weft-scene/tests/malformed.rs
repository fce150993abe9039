//! A table of malformed scenes, meshes and fabric files. Each case marks with `⟦` the
//! place (in whichever file) where the problem is; the test strips the marker, loads the
//! scene and checks that the error names that file, line and column and says what is
//! wrong. The expected places come from the marker, not from the loader.

use std::path::{Path, PathBuf};

use weft_scene::{LoadOptions, load_file};

const MARK: char = '⟦';

struct Case {
    name: &'static str,
    /// (file name, content); the first is the scene loaded.
    files: Vec<(&'static str, Vec<u8>)>,
    /// Substrings the message must contain.
    says: &'static [&'static str],
    /// For errors without a place (binary files): the file the error must name.
    whole_file: Option<&'static str>,
}

fn scene(body: &str) -> Vec<u8> {
    format!("<scene version=\"3.0.0\">\n{body}\n</scene>\n").into_bytes()
}

fn case(name: &'static str, body: &str, says: &'static [&'static str]) -> Case {
    Case {
        name,
        files: vec![("scene.xml", scene(body))],
        says,
        whole_file: None,
    }
}

fn with(mut c: Case, file: &'static str, content: impl Into<Vec<u8>>) -> Case {
    c.files.push((file, content.into()));
    c
}

fn ply_header(format: &str, nv: usize, nf: usize) -> String {
    format!(
        "ply\nformat {format} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

fn truncated_binary_ply() -> Vec<u8> {
    let mut b = ply_header("binary_little_endian", 3, 1).into_bytes();
    for v in [0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] {
        b.extend(v.to_le_bytes()); // the last vertex's z is missing
    }
    b
}

fn cases() -> Vec<Case> {
    let mesh = |file: &str| {
        format!(
            "<shape type=\"{}\"><string name=\"filename\" value=\"{file}\"/></shape>",
            &file[file.len() - 3..]
        )
    };
    vec![
        case(
            "unclosed element",
            "<shape type=\"cube\">\n⟦</scene>",
            &["invalid XML"],
        ),
        Case {
            name: "root is not scene",
            files: vec![(
                "scene.xml",
                "⟦<scen version=\"3.0.0\"/>".as_bytes().to_vec(),
            )],
            says: &["expected <scene"],
            whole_file: None,
        },
        Case {
            name: "missing version",
            files: vec![("scene.xml", "\n  ⟦<scene>\n</scene>".as_bytes().to_vec())],
            says: &["'version'"],
            whole_file: None,
        },
        Case {
            name: "old version",
            files: vec![(
                "scene.xml",
                "<scene version=\"⟦0.6.0\"/>".as_bytes().to_vec(),
            )],
            says: &["unsupported scene version"],
            whole_file: None,
        },
        case(
            "unknown top-level tag",
            "  ⟦<shap type=\"cube\"/>",
            &["unexpected element <shap>", "did you mean 'shape'?"],
        ),
        case(
            "unknown bsdf type",
            "<shape type=\"cube\">\n  <bsdf type=\"⟦difuse\"/>\n</shape>",
            &["unknown bsdf type 'difuse'", "did you mean 'diffuse'?"],
        ),
        case(
            "unknown shape type",
            "<shape type=\"⟦sphear\"/>",
            &["unknown shape type", "sphere"],
        ),
        case(
            "unused property",
            "<shape type=\"cube\">\n    ⟦<float name=\"radius\" value=\"2\"/>\n</shape>",
            &["unused property 'radius'", "flip_normals"],
        ),
        case(
            "wrong property type",
            "<sensor type=\"perspective\">\n ⟦<string name=\"fov\" value=\"40\"/>\n</sensor>",
            &["'fov'", "must be a float, found a string"],
        ),
        case(
            "not a number",
            "<sensor type=\"perspective\"><float name=\"fov\" value=\"⟦forty\"/></sensor>",
            &["'forty' is not a number"],
        ),
        case(
            "NaN float",
            "<sensor type=\"perspective\"><float name=\"fov\" value=\"⟦nan\"/></sensor>",
            &["not a finite number"],
        ),
        case(
            "fov out of range",
            "<sensor type=\"perspective\">⟦<float name=\"fov\" value=\"200\"/></sensor>",
            &["'fov'", "got 200"],
        ),
        case(
            "integer with a fraction",
            "<sensor type=\"perspective\"><film type=\"hdrfilm\"><integer name=\"width\" value=\"⟦12.5\"/></film></sensor>",
            &["not an integer"],
        ),
        case(
            "zero film width",
            "<sensor type=\"perspective\"><film type=\"hdrfilm\">\n⟦<integer name=\"width\" value=\"0\"/></film></sensor>",
            &["'width'", "1 ..= 16384"],
        ),
        case(
            "bad boolean",
            "<shape type=\"cube\"><boolean name=\"flip_normals\" value=\"⟦yes\"/></shape>",
            &["not a boolean"],
        ),
        case(
            "rgb with two numbers",
            "<shape type=\"cube\"><bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"⟦0.1, 0.2\"/></bsdf></shape>",
            &["expected 3 numbers"],
        ),
        case(
            "albedo above one",
            "<shape type=\"cube\"><bsdf type=\"diffuse\">⟦<rgb name=\"reflectance\" value=\"1.5\"/></bsdf></shape>",
            &["reflectance in [0, 1]"],
        ),
        case(
            "negative sample count",
            "<sensor type=\"perspective\"><sampler type=\"independent\">⟦<integer name=\"sample_count\" value=\"-4\"/></sampler></sensor>",
            &["sample_count"],
        ),
        case(
            "unknown sampler",
            "<sensor type=\"perspective\"><sampler type=\"⟦sobol\"/></sensor>",
            &["unknown sampler type 'sobol'", "independent"],
        ),
        case(
            "undefined parameter",
            "<sensor type=\"perspective\"><sampler type=\"independent\"><integer name=\"sample_count\" value=\"⟦$spp\"/></sampler></sensor>",
            &["undefined parameter '$spp'", "-D spp="],
        ),
        Case {
            name: "unknown attribute on scene",
            files: vec![(
                "scene.xml",
                b"<scene version=\"3.0.0\" \xe2\x9f\xa6verison=\"3.0.0\">\n</scene>\n".to_vec(),
            )],
            says: &["unknown attribute 'verison' on <scene>"],
            whole_file: None,
        },
        case(
            "a lobe width that needs too many nodes",
            "<shape type=\"cube\"><bsdf type=\"microcylinder\"><string name=\"preset\" value=\"velvet\"/>⟦<float name=\"warp.gamma_s\" value=\"1e-6\"/></bsdf></shape>",
            &["warp.gamma_s", "at most 65536", "quadrature nodes"],
        ),
        case(
            "a default that uses a later default",
            "<default name=\"spp\" value=\"⟦$base\"/>\n<default name=\"base\" value=\"4\"/>",
            &[
                "'$base' is defined by the <default> at line 3, below this one",
                "move <default name=\"base\"> up",
            ],
        ),
        case(
            "a default that uses itself",
            "<default name=\"a\" value=\"⟦x$a\"/>",
            &["<default name=\"a\"> uses '$a', its own value"],
        ),
        case(
            "unknown ref id",
            "<bsdf type=\"diffuse\" id=\"mat\"/>\n<shape type=\"cube\"><ref id=\"⟦mat2\"/></shape>",
            &["no object has id 'mat2'", "did you mean 'mat'?"],
        ),
        case(
            "a ref in a scene without ids",
            "<shape type=\"cube\"><ref id=\"⟦mat\"/></shape>",
            &["no object has id 'mat'; the scene gives no object an id"],
        ),
        case(
            "duplicate id",
            "<bsdf type=\"diffuse\" id=\"a\"/>\n<bsdf type=\"diffuse\" id=\"⟦a\"/>",
            &["id 'a' is already used"],
        ),
        case(
            "unknown attribute",
            "<shape type=\"cube\" flip=\"⟦true\"/>",
            &["unknown attribute 'flip'"],
        ),
        case(
            "text inside an element",
            "<shape type=\"cube\">\n   ⟦hello\n</shape>",
            &["unexpected text 'hello'"],
        ),
        case(
            "unknown transform operation",
            "<shape type=\"cube\"><transform name=\"to_world\">\n  ⟦<rotat z=\"1\" angle=\"3\"/></transform></shape>",
            &[
                "unknown transform operation <rotat>",
                "did you mean 'rotate'?",
            ],
        ),
        case(
            "singular transform",
            "<shape type=\"cube\">⟦<transform name=\"to_world\"><scale value=\"0\"/></transform></shape>",
            &["singular"],
        ),
        case(
            "degenerate lookat",
            "<sensor type=\"perspective\"><transform name=\"to_world\"><lookat origin=\"0,0,5\" target=\"0,0,0\" up=\"⟦0,0,1\"/></transform></sensor>",
            &["parallel to the viewing direction"],
        ),
        case(
            "area emitter outside a shape",
            "⟦<emitter type=\"area\"/>",
            &["must be nested in a <shape>"],
        ),
        case(
            "point emitter inside a shape",
            "<shape type=\"cube\">⟦<emitter type=\"point\"/></shape>",
            &["only an 'area' emitter"],
        ),
        case(
            "twosided with three bsdfs",
            "<shape type=\"cube\"><bsdf type=\"twosided\"><bsdf type=\"diffuse\"/><bsdf type=\"diffuse\"/>⟦<bsdf type=\"diffuse\"/></bsdf></shape>",
            &["one or two nested <bsdf>s (front and back), not more"],
        ),
        case(
            "blendbsdf with one bsdf",
            "<shape type=\"cube\">⟦<bsdf type=\"blendbsdf\"><bsdf type=\"diffuse\"/></bsdf></shape>",
            &["needs two nested <bsdf>s, found 1"],
        ),
        case(
            "blendbsdf weight out of range",
            "<shape type=\"cube\"><bsdf type=\"blendbsdf\">⟦<float name=\"weight\" value=\"1.5\"/><bsdf type=\"diffuse\"/><bsdf type=\"diffuse\"/></bsdf></shape>",
            &["weight"],
        ),
        case(
            "unknown preset",
            "<shape type=\"cube\"><bsdf type=\"microcylinder\">⟦<string name=\"preset\" value=\"velvett\"/></bsdf></shape>",
            &["unknown preset 'velvett'", "did you mean 'velvet'?"],
        ),
        case(
            "microcylinder without a fabric",
            "<shape type=\"cube\">⟦<bsdf type=\"microcylinder\"/></shape>",
            &["needs 'preset'"],
        ),
        // eta = 0 is Mitsuba's `none` (with k = 1) and finite in weft's Fresnel even with
        // k = 0, so it loads; a negative index does not.
        case(
            "conductor with a negative eta",
            "<shape type=\"cube\"><bsdf type=\"conductor\">\n  ⟦<rgb name=\"eta\" value=\"0, -0.5, 0\"/><rgb name=\"k\" value=\"0, 0, 0\"/></bsdf></shape>",
            &["'eta'", ">= 0 in every channel"],
        ),
        case(
            "conductor with a negative k",
            "<shape type=\"cube\"><bsdf type=\"conductor\"><rgb name=\"eta\" value=\"0.2, 0.9, 1.1\"/>\n  ⟦<rgb name=\"k\" value=\"3, -1, 2\"/></bsdf></shape>",
            &["'k'", ">= 0 in every channel"],
        ),
        case(
            "fabric override out of range",
            "<shape type=\"cube\"><bsdf type=\"microcylinder\"><string name=\"preset\" value=\"velvet\"/>\n  ⟦<float name=\"warp.eta\" value=\"0.9\"/></bsdf></shape>",
            &["warp.eta", "> 1"],
        ),
        case(
            "misspelt fabric override",
            "<shape type=\"cube\"><bsdf type=\"microcylinder\"><string name=\"preset\" value=\"velvet\"/>\n  ⟦<float name=\"warp.gama_s\" value=\"3\"/></bsdf></shape>",
            &[
                "unused property 'warp.gama_s'",
                "did you mean 'warp.gamma_s'?",
            ],
        ),
        case(
            "bad offsets list",
            "<shape type=\"cube\"><bsdf type=\"microcylinder\"><string name=\"preset\" value=\"velvet\"/>⟦<string name=\"weft.offsets\" value=\"-20, x\"/></bsdf></shape>",
            &["'x' is not a finite number"],
        ),
        with(
            case(
                "error inside a fabric file",
                "<shape type=\"cube\"><bsdf type=\"microcylinder\"><string name=\"fabric\" value=\"f.toml\"/></bsdf></shape>",
                &["unknown key 'gama_s'", "fabric file of"],
            ),
            "f.toml",
            "preset = \"velvet\"\n[warp]\n⟦gama_s = 3\n",
        ),
        case(
            "missing fabric file",
            "<shape type=\"cube\"><bsdf type=\"microcylinder\">⟦<string name=\"fabric\" value=\"nope.toml\"/></bsdf></shape>",
            &["nope.toml does not exist"],
        ),
        with(
            case(
                "a PLY file with a byte order mark",
                &mesh("m.ply"),
                &["first line must be 'ply'", "byte order mark"],
            ),
            "m.ply",
            format!("⟦\u{feff}{}", ply_header("ascii", 3, 1)),
        ),
        case(
            "missing mesh file",
            "<shape type=\"obj\">⟦<string name=\"filename\" value=\"missing/nope.obj\"/></shape>",
            &["the mesh file", "missing/nope.obj does not exist"],
        ),
        case(
            "missing texture",
            "<shape type=\"cube\"><bsdf type=\"diffuse\"><texture name=\"reflectance\" type=\"bitmap\">⟦<string name=\"filename\" value=\"wood.png\"/></texture></bsdf></shape>",
            &["wood.png does not exist"],
        ),
        with(
            case("NaN in an OBJ vertex", &mesh("m.obj"), &["not finite"]),
            "m.obj",
            "v 0 0 0\nv 1 ⟦nan 0\nv 0 1 0\nf 1 2 3\n",
        ),
        with(
            case(
                "OBJ face index out of range",
                &mesh("m.obj"),
                &["index 4 is out of range"],
            ),
            "m.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 ⟦4\n",
        ),
        with(
            case("OBJ vertex cut short", &mesh("m.obj"), &["ends early"]),
            "m.obj",
            "v 0 0 0\nv 1 0⟦\n",
        ),
        with(
            case(
                "PLY face index out of range",
                &mesh("m.ply"),
                &["refers to vertex 7", "face 0 of 1"],
            ),
            "m.ply",
            ply_header("ascii", 3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7⟦\n",
        ),
        with(
            case("PLY NaN vertex", &mesh("m.ply"), &["non-finite position"]),
            "m.ply",
            ply_header("ascii", 3, 1) + "0 0 0\n1 nan 0⟦\n0 1 0\n3 0 1 2\n",
        ),
        with(
            case(
                "PLY unknown property type",
                &mesh("m.ply"),
                &["unknown property type 'float3'"],
            ),
            "m.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty ⟦float3 x\nend_header\n",
        ),
        // The header is 169 bytes; 8 floats (32 bytes) follow before the file ends.
        with(
            Case {
                whole_file: Some("m.ply"),
                ..case(
                    "truncated binary PLY",
                    &mesh("m.ply"),
                    &["byte 201", "truncated", "vertex 2 of 3, property 'z'"],
                )
            },
            "m.ply",
            truncated_binary_ply(),
        ),
        with(
            with(
                case(
                    "cyclic include",
                    "<include filename=\"a.xml\"/>",
                    &["cyclic include", "a.xml -> ", "b.xml"],
                ),
                "a.xml",
                scene("<include filename=\"b.xml\"/>"),
            ),
            "b.xml",
            scene("<include filename=\"⟦a.xml\"/>"),
        ),
        case(
            "missing include",
            "<include filename=\"⟦other.xml\"/>",
            &["other.xml does not exist"],
        ),
        with(
            case(
                "error inside an include",
                "<include filename=\"inc.xml\"/>",
                &["unknown shape type"],
            ),
            "inc.xml",
            scene("<shape type=\"⟦cub\"/>"),
        ),
        case(
            "bsdf referring to itself",
            "<bsdf type=\"twosided\" id=\"a\">⟦<ref id=\"a\"/></bsdf>",
            &["cycle of references", "'a' (", "scene.xml:2) -> 'a'"],
        ),
        case(
            "two bsdfs referring to each other",
            "<bsdf type=\"twosided\" id=\"a\"><ref id=\"b\"/></bsdf>\n\
             <bsdf type=\"twosided\" id=\"b\">⟦<ref id=\"a\"/></bsdf>\n\
             <shape type=\"sphere\"><ref id=\"b\"/></shape>",
            &[
                "cycle of references",
                "scene.xml:2) -> 'b' (",
                "scene.xml:3) -> 'a'",
            ],
        ),
        case(
            "nested bsdf referring to itself",
            "<shape type=\"sphere\"><bsdf type=\"twosided\" id=\"n\">⟦<ref id=\"n\"/></bsdf></shape>",
            &["cycle of references", "'n'"],
        ),
        case(
            "sphere too large for the renderer",
            "⟦<shape type=\"sphere\"><float name=\"radius\" value=\"1e38\"/></shape>",
            &["<shape type=\"sphere\">", "beyond weft's limit of 1e15"],
        ),
        case(
            "cube scaled beyond the renderer's limit",
            "⟦<shape type=\"cube\"><transform name=\"to_world\"><scale value=\"1e20\"/></transform></shape>",
            &["<shape type=\"cube\">", "beyond weft's limit of 1e15"],
        ),
        case(
            "reference chain deeper than the limit",
            &ref_chain(300, 256),
            &["deeper than 256 levels", "the path starts at <bsdf>"],
        ),
    ]
}

/// A chain of `n` bsdfs, each but the first a `twosided` wrapper of the one before, with
/// the marker at the `<ref>` of link `mark`.
fn ref_chain(n: usize, mark: usize) -> String {
    let mut body = String::from("<bsdf type=\"diffuse\" id=\"b0\"/>\n");
    for i in 1..n {
        let m = if i == mark { "⟦" } else { "" };
        body += &format!(
            "<bsdf type=\"twosided\" id=\"b{i}\">{m}<ref id=\"b{}\"/></bsdf>\n",
            i - 1
        );
    }
    body
}

fn position_of_mark(text: &str) -> Option<(usize, usize)> {
    let i = text.find(MARK)?;
    let before = &text[..i];
    let line = before.matches('\n').count() + 1;
    let col = before[before.rfind('\n').map_or(0, |j| j + 1)..]
        .chars()
        .count()
        + 1;
    Some((line, col))
}

#[test]
fn malformed_inputs_name_the_file_line_and_column() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("malformed");
    let cases = cases();
    assert!(cases.len() >= 25);
    let mut failures = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let dir = root.join(format!("{k:02}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut expected: Option<(PathBuf, Option<(usize, usize)>)> = None;
        for (name, content) in &c.files {
            let path = dir.join(name);
            let content = match std::str::from_utf8(content) {
                Ok(text) if text.contains(MARK) => {
                    expected = Some((path.clone(), position_of_mark(text)));
                    text.replace(MARK, "").into_bytes()
                }
                _ => content.clone(),
            };
            std::fs::write(&path, content).unwrap();
        }
        if let Some(f) = c.whole_file {
            expected = Some((dir.join(f), None));
        }
        let (want_file, want_pos) =
            expected.unwrap_or_else(|| panic!("case '{}' has no marker", c.name));
        let result = load_file(&dir.join(c.files[0].0), &LoadOptions::default());
        let err = match result {
            Ok(_) => {
                failures.push(format!("{}: loaded without an error", c.name));
                continue;
            }
            Err(e) => e,
        };
        let text = err.to_string();
        let mut problems = Vec::new();
        if Path::new(&err.file) != want_file {
            problems.push(format!(
                "file {} instead of {}",
                err.file,
                want_file.display()
            ));
        }
        let got = err.position.map(|p| (p.line, p.column));
        if got != want_pos {
            problems.push(format!("position {got:?} instead of {want_pos:?}"));
        }
        for s in c.says {
            if !text.contains(s) {
                problems.push(format!("no '{s}'"));
            }
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {}\n    error: {text}",
                c.name,
                problems.join("; ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
