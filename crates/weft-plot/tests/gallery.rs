//! The gallery renders every preset into a labelled, non-blank contact sheet.

use weft_bsdf::{Fabric, PRESET_KEYS};
use weft_plot::{GallerySettings, render_tiles, sheet_linear, sheet_png};

#[test]
fn gallery_of_every_preset_is_a_valid_labelled_sheet() {
    let fabrics: Vec<Fabric> = PRESET_KEYS
        .iter()
        .map(|k| Fabric::preset(k).unwrap())
        .collect();
    let named: Vec<(&Fabric, String)> = fabrics
        .iter()
        .zip(PRESET_KEYS)
        .map(|(f, k)| (f, k.to_string()))
        .collect();
    let settings = GallerySettings {
        tile: (48, 36),
        spp: 2,
        columns: 3,
        threads: Some(2),
    };
    let tiles = render_tiles(&named, &settings).unwrap();
    assert_eq!(tiles.len(), 6);
    // Each tile shows something lit, and the fabrics differ from one another.
    for (t, k) in tiles.iter().zip(PRESET_KEYS) {
        let mean = t.mean();
        assert!(
            mean.iter().all(|c| c.is_finite()) && mean.iter().sum::<f64>() > 1e-3,
            "{k}: {mean:?}"
        );
    }
    assert_ne!(tiles[0].pixels, tiles[5].pixels);

    let names: Vec<String> = PRESET_KEYS.iter().map(|k| k.to_string()).collect();
    let png = sheet_png(&tiles, &names, &settings).unwrap();
    let img = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    let label = (36u32 / 7).clamp(16, 40);
    assert_eq!(img.dimensions(), (3 * 48, 2 * (36 + label)));
    // The label strips hold dark text on white; the tiles are not one colour.
    let strip_dark = (0..3 * 48)
        .flat_map(|x| (36..36 + label).map(move |y| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 128))
        .count();
    assert!(strip_dark > 10, "no label text: {strip_dark} dark pixels");
    let mut colours: Vec<[u8; 3]> = (0..48)
        .flat_map(|x| (0..36).map(move |y| (x, y)))
        .map(|(x, y)| img.get_pixel(x, y).0)
        .collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 10,
        "tile is nearly flat: {} colours",
        colours.len()
    );

    let linear = sheet_linear(&tiles, &settings);
    assert_eq!((linear.width, linear.height), (3 * 48, 2 * 36));
    assert_eq!(linear.pixels[0], tiles[0].pixels[0]);
    assert_eq!(linear.pixels[(36 * 144 + 48) as usize], tiles[4].pixels[0]);
}

#[test]
fn gallery_rejects_bad_settings() {
    let f = Fabric::preset("velvet").unwrap();
    let bad = GallerySettings {
        spp: 0,
        ..GallerySettings::default()
    };
    let e = weft_plot::render_tile(&f, &bad).unwrap_err().to_string();
    assert!(e.starts_with("spp:"), "{e}");
    assert!(render_tiles(&[], &GallerySettings::default()).is_err());
}
