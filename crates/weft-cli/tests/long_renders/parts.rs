//! Reading the EXR parts weft writes, and comparing them bit for bit.

use super::*;

/// One EXR written by `weft render` or `weft merge`.
#[derive(Debug)]
pub(crate) struct Part {
    pub(crate) path: PathBuf,
    /// Display window: origin and size (the full image).
    pub(crate) display: ((i32, i32), (usize, usize)),
    /// Data window origin (the rendered region).
    pub(crate) origin: (i32, i32),
    /// Data window size.
    pub(crate) size: (usize, usize),
    pub(crate) r: Vec<f32>,
    pub(crate) g: Vec<f32>,
    pub(crate) b: Vec<f32>,
    pub(crate) spp: Vec<u32>,
    /// Text attributes of the header (image and layer level).
    pub(crate) text: BTreeMap<String, String>,
}

impl Part {
    /// Index into the channel vectors of absolute pixel (x, y), if inside the data window.
    pub(crate) fn index(&self, x: i32, y: i32) -> Option<usize> {
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        if dx < 0 || dy < 0 || dx as usize >= self.size.0 || dy as usize >= self.size.1 {
            return None;
        }
        Some(dy as usize * self.size.0 + dx as usize)
    }

    /// Absolute coordinates of channel index `i`.
    pub(crate) fn coords(&self, i: usize) -> (i32, i32) {
        (
            self.origin.0 + (i % self.size.0) as i32,
            self.origin.1 + (i / self.size.0) as i32,
        )
    }

    pub(crate) fn pixel(&self, i: usize) -> String {
        format!(
            "RGB ({:e}, {:e}, {:e}) spp {}",
            self.r[i], self.g[i], self.b[i], self.spp[i]
        )
    }

    pub(crate) fn same_pixel(&self, i: usize, other: &Part, j: usize) -> bool {
        self.r[i].to_bits() == other.r[j].to_bits()
            && self.g[i].to_bits() == other.g[j].to_bits()
            && self.b[i].to_bits() == other.b[j].to_bits()
            && self.spp[i] == other.spp[j]
    }

    /// The header field `key` (`version`, `sceneHash`, `seed`, `seedOffset`), from the one
    /// text attribute `weft.part` = `version=..;sceneHash=..;batches=seed:offset,..` (one
    /// attribute, because the EXR writer orders several unpredictably and a merge of tiles
    /// must give the very bytes of the single render). A batch field needs exactly one batch.
    pub(crate) fn meta(&self, key: &str) -> String {
        let Some(part) = self.text.get("weft.part") else {
            panic!(
                "{}: no weft.part attribute (looking for {key}); text attributes: {:?}",
                self.path.display(),
                self.text
            );
        };
        let field = |name: &str| {
            part.split(';')
                .find_map(|f| f.strip_prefix(name)?.strip_prefix('='))
                .unwrap_or_else(|| {
                    panic!("{}: weft.part {part:?} has no {name}", self.path.display())
                })
                .to_owned()
        };
        match key {
            "seed" | "seedOffset" => {
                let batches = field("batches");
                let (seed, offset) = batches
                    .split_once(':')
                    .filter(|_| !batches.contains(','))
                    .unwrap_or_else(|| {
                        panic!(
                            "{}: weft.part batches {batches:?} is not one seed:offset",
                            self.path.display()
                        )
                    });
                if key == "seed" { seed } else { offset }.to_owned()
            }
            _ => field(key),
        }
    }
}

pub(crate) fn read_part(path: &Path) -> Part {
    // The reader's builder methods are trait methods of the prelude.
    use exr::prelude::*;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .unwrap_or_else(|e| panic!("reading {} as EXR: {e}", path.display()));
    assert_eq!(
        image.layer_data.len(),
        1,
        "{}: a part has exactly one layer",
        path.display()
    );
    let layer = &image.layer_data[0];
    let mut text = BTreeMap::new();
    for (k, v) in image.attributes.other.iter().chain(&layer.attributes.other) {
        if let AttributeValue::Text(t) = v {
            text.insert(k.to_string(), t.to_string());
        }
    }
    let channel = |name: &str| {
        &layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .unwrap_or_else(|| {
                let names: Vec<String> = layer
                    .channel_data
                    .list
                    .iter()
                    .map(|c| c.name.to_string())
                    .collect();
                panic!("{}: no channel {name}; channels: {names:?}", path.display())
            })
            .sample_data
    };
    let f32s = |name: &str| match channel(name) {
        FlatSamples::F32(v) => v.clone(),
        other => panic!(
            "{}: channel {name} should be f32, is {:?}",
            path.display(),
            std::mem::discriminant(other)
        ),
    };
    let spp = match channel("spp") {
        FlatSamples::U32(v) => v.clone(),
        _ => panic!("{}: channel spp should be u32", path.display()),
    };
    let dw = image.attributes.display_window;
    Part {
        path: path.to_owned(),
        display: (
            (dw.position.x(), dw.position.y()),
            (dw.size.x(), dw.size.y()),
        ),
        origin: (
            layer.attributes.layer_position.x(),
            layer.attributes.layer_position.y(),
        ),
        size: (layer.size.x(), layer.size.y()),
        r: f32s("R"),
        g: f32s("G"),
        b: f32s("B"),
        spp,
        text,
    }
}

/// Panics unless `a` and `b` have the same windows and bit-identical R, G, B and spp; the
/// message names the first differing pixel and how many differ.
/// Renders `scene` at `res` and `spp` on two threads with `extra` flags into `out` (removed
/// first), and reads the part back.
pub(crate) fn render_part(scene: &str, res: &str, spp: &str, extra: &[&str], out: &Path) -> Part {
    clean(&[out]);
    let mut args = vec![
        scene,
        "--resolution",
        res,
        "--spp",
        spp,
        "--threads",
        "2",
        "-o",
        s(out),
    ];
    args.extend_from_slice(extra);
    let run = render(&args);
    assert_ok(&run, &format!("rendering {} {extra:?}", out.display()));
    read_part(out)
}

pub(crate) fn assert_same_pixels(a: &Part, b: &Part, what: &str) {
    assert_eq!(
        (a.display, a.origin, a.size),
        (b.display, b.origin, b.size),
        "{what}: windows (display, data origin, data size) of {} and {} differ",
        a.path.display(),
        b.path.display()
    );
    let differing: Vec<usize> = (0..a.spp.len())
        .filter(|&i| !a.same_pixel(i, b, i))
        .collect();
    if let Some(&i) = differing.first() {
        let (x, y) = a.coords(i);
        panic!(
            "{what}: {} of {} pixels differ; first at ({x}, {y}): {} has {}, {} has {}",
            differing.len(),
            a.spp.len(),
            a.path.display(),
            a.pixel(i),
            b.path.display(),
            b.pixel(i)
        );
    }
}

/// Panics unless every pixel of `part` is bit-identical to the same pixel of `full`.
pub(crate) fn assert_region_matches(part: &Part, full: &Part, what: &str) {
    assert_eq!(
        part.display,
        full.display,
        "{what}: display windows of {} and {} differ",
        part.path.display(),
        full.path.display()
    );
    for i in 0..part.spp.len() {
        let (x, y) = part.coords(i);
        let j = full.index(x, y).unwrap_or_else(|| {
            panic!(
                "{what}: pixel ({x}, {y}) of {} is outside {}",
                part.path.display(),
                full.path.display()
            )
        });
        assert!(
            part.same_pixel(i, full, j),
            "{what}: first differing pixel ({x}, {y}): {} has {}, {} has {}",
            part.path.display(),
            part.pixel(i),
            full.path.display(),
            full.pixel(j)
        );
    }
}

/// The sample count every pixel has; panics, naming the first odd pixel, unless uniform.
pub(crate) fn uniform_spp(part: &Part) -> u32 {
    let n = part.spp[0];
    if let Some(i) = part.spp.iter().position(|&s| s != n) {
        let (x, y) = part.coords(i);
        panic!(
            "{}: spp is not uniform: pixel (0, 0) of the data window has {n}, ({x}, {y}) has {}",
            part.path.display(),
            part.spp[i]
        );
    }
    n
}

/// Panics unless the two files hold the same bytes, naming the first differing offset.
pub(crate) fn assert_same_bytes(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    if x != y {
        let first = x.iter().zip(&y).position(|(p, q)| p != q);
        panic!(
            "{} ({} bytes) and {} ({} bytes) differ; first differing byte: {first:?}",
            a.display(),
            x.len(),
            b.display(),
            y.len()
        );
    }
}

/// Width and height from a PNG's IHDR chunk.
pub(crate) fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    assert!(
        bytes.len() >= 24 && bytes.starts_with(b"\x89PNG"),
        "{} is not a PNG",
        path.display()
    );
    let be = |o: usize| u32::from_be_bytes(bytes[o..o + 4].try_into().unwrap());
    (be(16), be(20))
}
