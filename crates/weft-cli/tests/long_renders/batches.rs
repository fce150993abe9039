//! Seed-offset batches merge into an unbiased image with exact sample counts.

use super::*;

const BATCH_RES: &str = "32x24";

fn render_batch(dir: &Path, name: &str, spp: &str, offset: Option<&str>) -> Part {
    let out = dir.join(format!("{name}.exr"));
    let mut args = vec![
        CORNELL,
        "--resolution",
        BATCH_RES,
        "--spp",
        spp,
        "--threads",
        "2",
        "-o",
        s(&out),
    ];
    if let Some(k) = offset {
        args.extend(["--seed-offset", k]);
    }
    let run = render(&args);
    assert_ok(&run, &format!("rendering batch {name}"));
    read_part(&out)
}

/// R + G + B of every pixel.
fn sums(p: &Part) -> Vec<f64> {
    (0..p.spp.len())
        .map(|i| p.r[i] as f64 + p.g[i] as f64 + p.b[i] as f64)
        .collect()
}

#[test]
fn seed_offset_batches_merge_into_an_unbiased_image_with_exact_counts() {
    let dir = scratch_dir("batches");
    let plain8 = render_batch(&dir, "plain8", "8", None);
    let a = render_batch(&dir, "offset0-spp8", "8", Some("0"));
    let b = render_batch(&dir, "offset1-spp24", "24", Some("1"));
    let plain32 = render_batch(&dir, "plain32", "32", None);

    // Offset 0 is exactly the plain render.
    assert_same_pixels(&a, &plain8, "--seed-offset 0 vs no --seed-offset");
    assert_eq!(a.meta("seedOffset"), "0", "batch a's seed offset");
    assert_eq!(b.meta("seedOffset"), "1", "batch b's seed offset");

    let merged_path = dir.join("merged.exr");
    let run = merge(&[s(&a.path), s(&b.path), "-o", s(&merged_path)]);
    assert_ok(&run, "merging the two batches");
    let m = read_part(&merged_path);
    assert_eq!(
        (m.display, m.origin, m.size),
        (a.display, a.origin, a.size),
        "merged windows"
    );
    assert_eq!(uniform_spp(&m), 32, "merged spp = 8 + 24");

    // The merge weights by sample count: m = (8 a + 24 b) / 32, up to f32 rounding.
    for i in 0..m.spp.len() {
        for (c, (mv, av, bv)) in [(&m.r, &a.r, &b.r), (&m.g, &a.g, &b.g), (&m.b, &a.b, &b.b)]
            .into_iter()
            .enumerate()
        {
            let want = (8.0 * av[i] as f64 + 24.0 * bv[i] as f64) / 32.0;
            let got = mv[i] as f64;
            assert!(
                (got - want).abs() <= 1e-5 * want.abs() + 1e-30,
                "merged pixel {:?} channel {}: {got:e}, but (8 * {:e} + 24 * {:e}) / 32 = {want:e}",
                m.coords(i),
                ["R", "G", "B"][c],
                av[i],
                bv[i]
            );
        }
    }

    // Unbiased: against the plain 32 spp render, the per-pixel difference d has mean ~0.
    // Pixels are independent, so the standard error of mean(d) over n pixels is
    // sd(d) / sqrt(n), with sd(d) the spread of d across pixels (it estimates the average
    // per-pixel noise; d's own mean is ~0 so it is not inflated by the image's content).
    // |z| < 5 per channel; the seeds are fixed, so this cannot flake: it either holds or is a
    // bias of at least 5 standard errors.
    for (c, (mv, pv)) in [(&m.r, &plain32.r), (&m.g, &plain32.g), (&m.b, &plain32.b)]
        .into_iter()
        .enumerate()
    {
        let d: Vec<f64> = mv
            .iter()
            .zip(pv)
            .map(|(x, y)| *x as f64 - *y as f64)
            .collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let se = (var / n).sqrt();
        assert!(
            se > 0.0 && mean.abs() < 5.0 * se,
            "channel {}: merged batches minus plain 32 spp has mean {mean:e}, standard error \
             {se:e} (z = {:.2}): the batches are biased",
            ["R", "G", "B"][c],
            mean / se
        );
    }

    // Independent: offset 1 with 8 spp is not offset 0's 8 samples again. The pixels
    // differ, and their noise (against a separate 256 spp batch) is uncorrelated:
    // correlation ~ 0 +- 1/sqrt(768) for independent batches (plus ~0.03 from the
    // reference's own noise), near 1 if the batches share most samples.
    let b8 = render_batch(&dir, "offset1-spp8", "8", Some("1"));
    let differing = (0..a.spp.len())
        .filter(|&i| !a.same_pixel(i, &b8, i))
        .count();
    assert!(
        differing * 2 > a.spp.len(),
        "only {differing} of {} pixels differ between --seed-offset 0 and 1 at 8 spp",
        a.spp.len()
    );
    let reference = sums(&render_batch(&dir, "offset5-spp256", "256", Some("5")));
    let ea: Vec<f64> = sums(&a)
        .iter()
        .zip(&reference)
        .map(|(x, r)| x - r)
        .collect();
    let eb: Vec<f64> = sums(&b8)
        .iter()
        .zip(&reference)
        .map(|(x, r)| x - r)
        .collect();
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
    let rho = dot(&ea, &eb) / (dot(&ea, &ea) * dot(&eb, &eb)).sqrt();
    assert!(
        rho < 0.3,
        "the noise of --seed-offset 0 and 1 is correlated ({rho:.3}): the batches share samples"
    );
}

// ---------------------------------------------------------------------------------------------
