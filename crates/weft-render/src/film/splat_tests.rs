//! The splatting gather's tests: a step edge against the closed-form filtered step, a
//! non-finite sample, and the gather's sums against the per-sample definition.

use std::f64::consts::PI;

use super::*;
use crate::film::PixelAccumulator;
use crate::rng::SampleStream;

/// erf by its Taylor series (enough terms for |x| < 3 to 1e-12).
fn erf(x: f64) -> f64 {
    let (mut term, mut sum) = (x, x);
    for n in 1..120 {
        term *= -x * x / n as f64;
        sum += term / (2 * n + 1) as f64;
    }
    sum * 2.0 / PI.sqrt()
}

/// The integral of the truncated Gaussian `exp(-x^2 / 2 sigma^2) - e_r` over
/// `[-r, t]`, `t` within `[-r, r]`: closed form.
fn integral(t: f64, r: f64, sigma: f64) -> f64 {
    let s = sigma * 2f64.sqrt();
    let e_r = (-(r * r) / (2.0 * sigma * sigma)).exp();
    sigma * (PI / 2.0).sqrt() * (erf(t / s) - erf(-r / s)) - e_r * (t + r)
}

#[test]
fn a_step_edge_is_the_filtered_step() {
    // Radiance 1 left of x = 6.3 in the film and 0 right of it, on a 12 x 5 image.
    // Samples are uniform, one per pixel per index, so the expected weighted sums of a
    // pixel whose filter lies inside the image are integrals, and the y integrals
    // cancel: the value at the pixel centred at c is F(6.3 - c), F(t) the share of
    // the filter's integral left of t. Row 2 (its support [0.5, 4.5] inside the
    // image), columns 2 to 9 (supports inside [0, 12]).
    let (r, sigma, edge) = (2.0f64, 0.5f64, 6.3f64);
    let filter = Filter::Gaussian {
        radius: r as f32,
        sigma: sigma as f32,
    };
    let (w, h) = (12u32, 5u32);
    let rect = Region::full((w, h));
    let mut tile = FilmTile {
        rect,
        pixels: vec![PixelAccumulator::default(); rect.area() as usize],
        extra: Vec::new(),
    };
    let mut window = SplatWindow::new(filter, rect, (w, h), 0);
    let n = 16000u32;
    for index in 0..n {
        window.take(|x, y, _| {
            let film = Vec2::new(x as f32, y as f32) + SampleStream::new(x, y, index, 99).next_2d();
            let l = if (film.x as f64) < edge { 1.0 } else { 0.0 };
            (film, Rgb::splat(l))
        });
        let s = window.gather(&mut tile, index);
        assert_eq!(
            s,
            IndexStats {
                samples: 60,
                dropped: 0
            }
        );
    }
    // Noise: the mean's variance is, to first order, E[Σ w² (L - m)²] / E[Σ w]² over
    // n indices, at most (∫g² / (∫g)²)² / n with |L - m| <= 1 (the x and y integrals
    // alike); ∫g² <= ∫exp(-x² / σ²) = σ √π. Five standard deviations, and 1 / n for
    // the ratio's bias.
    let total = integral(r, r, sigma);
    let ratio = sigma * PI.sqrt() / (total * total);
    let tolerance = 5.0 * ratio / (n as f64).sqrt() + 1.0 / n as f64;
    assert!(tolerance < 0.03, "{tolerance}");
    let mut seen_middle = false;
    for px in 2..=9u32 {
        let c = px as f64 + 0.5;
        let t = (edge - c).clamp(-r, r);
        let expected = integral(t, r, sigma) / total;
        let acc = &tile.pixels[(2 * w + px) as usize];
        assert_eq!(acc.taken(), n);
        let (m, _) = acc.finish_splat();
        assert!(
            (m.x as f64 - expected).abs() < tolerance,
            "pixel {px}: {} against {expected} (tolerance {tolerance})",
            m.x
        );
        seen_middle |= (0.2..0.8).contains(&expected);
    }
    assert!(seen_middle);
}

#[test]
fn a_non_finite_sample_is_dropped_from_every_pixel_it_reaches() {
    // Every sample 1 but pixel (3, 3)'s, which is NaN at index 0: no pixel's value
    // changes, the pixel itself counts its sample taken and not finite.
    let filter = Filter::default();
    let rect = Region {
        x0: 2,
        y0: 2,
        x1: 5,
        y1: 5,
    };
    let mut tile = FilmTile {
        rect,
        pixels: vec![PixelAccumulator::default(); 9],
        extra: vec![0.0; 9],
    };
    let mut window = SplatWindow::new(filter, rect, (8, 8), 1);
    for index in 0..2 {
        window.take(|x, y, values| {
            let bad = (x, y, index) == (3, 3, 0);
            values.push(if bad { f32::NAN } else { 2.0 });
            (Vec2::new(x as f32 + 0.5, y as f32 + 0.25), Rgb::splat(1.0))
        });
        let s = window.gather(&mut tile, index);
        assert_eq!(s.dropped, u64::from(index == 0));
    }
    for (j, acc) in tile.pixels.iter().enumerate() {
        assert_eq!(acc.finish_splat().0, Rgb::splat(1.0));
        assert_eq!(tile.extra[j] / acc.sum_w, 2.0);
        assert_eq!((acc.taken, acc.n), (2, if j == 4 { 1 } else { 2 }));
    }
    // Only the pixels at the index gathered take its samples.
    let before = tile.pixels.clone();
    tile.pixels[0].taken = 1;
    let s = window.gather(&mut tile, 1);
    assert_eq!(s.samples, 1);
    assert_eq!(tile.pixels[0].taken, 2);
    assert_eq!(tile.pixels[1..], before[1..]);
}

/// A tile's gather, sample by sample as the splatting film defines it: for each pixel
/// at the index, the finite samples of the image within `margin` of it in raster
/// order, each with the weight `w(dx) w(dy)` when that is positive.
fn reference_gather(
    filter: Filter,
    tile: &mut FilmTile,
    index: u32,
    resolution: (u32, u32),
    samples: &[(Vec2, Rgb, Vec<f32>)],
) {
    let m = filter.margin();
    let k = tile.extra.len() / tile.pixels.len();
    let tw = tile.rect.width();
    for (j, acc) in tile.pixels.iter_mut().enumerate() {
        if acc.taken != index {
            continue;
        }
        let (px, py) = (tile.rect.x0 + j as u32 % tw, tile.rect.y0 + j as u32 / tw);
        // Offsets in f64, where they are exact (in f32 they are not for positions
        // below 1, where the f32 spacing is finer than the offset's).
        let (cx, cy) = (px as f64 + 0.5, py as f64 + 0.5);
        let gauss = filter.gaussian().unwrap();
        for qy in py.saturating_sub(m)..(py + m + 1).min(resolution.1) {
            for qx in px.saturating_sub(m)..(px + m + 1).min(resolution.0) {
                let (film, l, values) = &samples[(qy * resolution.0 + qx) as usize];
                if !l.is_finite() || !values.iter().all(|v| v.is_finite()) {
                    continue;
                }
                let w = gauss.weight(film.x as f64 - cx) * gauss.weight(film.y as f64 - cy);
                if w > 0.0 {
                    acc.splat(*l, w);
                    for (s, &v) in tile.extra[j * k..(j + 1) * k].iter_mut().zip(values) {
                        *s += w as f64 * v as f64;
                    }
                }
            }
        }
        let (_, l, values) = &samples[(py * resolution.0 + px) as usize];
        acc.end_index(l.is_finite() && values.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn the_gather_makes_the_sums_of_the_definition_bit_for_bit() {
    // Radiance of both signs (sums that cross 0), some samples NaN or infinite,
    // extra channels or none, tiles at corners, edges and inside, margins 1 to 3, and
    // pixels at different indices: the gather's sums are the bits of the definition.
    let resolution = (11u32, 9u32);
    let tiles = [
        Region {
            x0: 0,
            y0: 0,
            x1: 4,
            y1: 3,
        },
        Region {
            x0: 4,
            y0: 3,
            x1: 9,
            y1: 7,
        },
        Region {
            x0: 8,
            y0: 6,
            x1: 11,
            y1: 9,
        },
        Region {
            x0: 0,
            y0: 0,
            x1: 11,
            y1: 9,
        },
    ];
    let filters = [
        Filter::default(),
        Filter::Gaussian {
            radius: 2.0,
            sigma: 0.5,
        },
        Filter::Gaussian {
            radius: 2.6,
            sigma: 0.9,
        },
        Filter::Gaussian {
            radius: 0.4,
            sigma: 0.3,
        },
    ];
    for (f, filter) in filters.into_iter().enumerate() {
        for (t, rect) in tiles.into_iter().enumerate() {
            for channels in [0usize, 2] {
                let n = rect.area() as usize;
                let fresh = FilmTile {
                    rect,
                    pixels: vec![PixelAccumulator::default(); n],
                    extra: vec![0.0; n * channels],
                };
                let (mut tile, mut expected) = (fresh.clone(), fresh.clone());
                // The same through the portable lanes (the other is AVX2 where the
                // processor has it).
                let mut portable = fresh;
                let mut window = SplatWindow::new(filter, rect, resolution, channels);
                for index in 0..6u32 {
                    let mut samples = Vec::new();
                    for y in 0..resolution.1 {
                        for x in 0..resolution.0 {
                            let mut s = SampleStream::new(x, y, index, 7 + f as u64);
                            let film = Vec2::new(x as f32, y as f32) + s.next_2d();
                            let u = s.next_2d();
                            let mut l = Rgb::new(u.x - 0.5, 3.0 * u.y, u.x * u.y - 0.2);
                            if (x + 2 * y + index) % 17 == 3 {
                                l.y = f32::NAN;
                            }
                            if (x + y + index) % 23 == 5 {
                                l.x = f32::INFINITY;
                            }
                            let mut values = vec![u.y - 0.7, u.x * 5.0][..channels].to_vec();
                            if channels > 0 && (x * y + index) % 19 == 4 {
                                values[1] = f32::NAN;
                            }
                            samples.push((film, l, values));
                        }
                    }
                    window.take(|x, y, values| {
                        let (film, l, v) = &samples[(y * resolution.0 + x) as usize];
                        values.extend_from_slice(v);
                        (*film, *l)
                    });
                    // A pixel set back to index 1 at index 2 catches up first.
                    if index == 2 {
                        tile.pixels[0].taken = 1;
                        expected.pixels[0].taken = 1;
                        portable.pixels[0].taken = 1;
                    }
                    if index == 2 {
                        window.gather(&mut tile, 1);
                        window.gather_any(Portable, &mut portable, 1);
                        reference_gather(filter, &mut expected, 1, resolution, &samples);
                    }
                    window.gather(&mut tile, index);
                    window.gather_any(Portable, &mut portable, index);
                    reference_gather(filter, &mut expected, index, resolution, &samples);
                    assert_eq!(tile.pixels, expected.pixels, "filter {f}, tile {t}");
                    let bits = |e: &[f64]| e.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&tile.extra),
                        bits(&expected.extra),
                        "filter {f}, tile {t}"
                    );
                    assert_eq!(portable.pixels, tile.pixels);
                    assert_eq!(bits(&portable.extra), bits(&tile.extra));
                }
                // Bits, not just values (PartialEq on f64 takes -0 for +0).
                for (a, b) in tile.pixels.iter().zip(&expected.pixels) {
                    assert_eq!(a.sum_w.to_bits(), b.sum_w.to_bits());
                    for c in 0..3 {
                        assert_eq!(a.sum_wl[c].to_bits(), b.sum_wl[c].to_bits());
                        assert_eq!(a.sum_w2l[c].to_bits(), b.sum_w2l[c].to_bits());
                        assert_eq!(a.sum_w2l2[c].to_bits(), b.sum_w2l2[c].to_bits());
                    }
                    assert_eq!(a.sum_w2.to_bits(), b.sum_w2.to_bits());
                }
                assert!(tile.pixels.iter().all(|p| p.taken == 6));
                assert!(tile.pixels.iter().any(|p| p.sum_w > 0.0));
            }
        }
    }
}

/// Tiles of 128 only where the region still makes eight of them per worker (counted by
/// hand: a partial tile at the right or bottom edge counts as one).
#[test]
fn large_splat_tiles_only_where_there_are_enough_of_them() {
    // 512 x 512: 4 x 4 = 16 tiles of 128, eight per worker for two.
    assert_eq!(splat_tile_size(512, 512, 2), 128);
    assert_eq!(splat_tile_size(512, 512, 3), SPLAT_TILE_SIZE);
    // 960 x 540: 8 x 5 = 40 (the last row 28 px high).
    assert_eq!(splat_tile_size(960, 540, 5), 128);
    assert_eq!(splat_tile_size(960, 540, 6), SPLAT_TILE_SIZE);
    // 128 x 128 is one tile: 64 keeps four for the workers.
    assert_eq!(splat_tile_size(128, 128, 1), SPLAT_TILE_SIZE);
    // 897 x 128: 8 x 1 tiles, the eighth one pixel wide; 896 x 128: 7. No workers counts
    // as one.
    assert_eq!(splat_tile_size(897, 128, 1), 128);
    assert_eq!(splat_tile_size(897, 128, 0), 128);
    assert_eq!(splat_tile_size(896, 128, 1), SPLAT_TILE_SIZE);
    assert_eq!(splat_tile_size(0, 0, 1), SPLAT_TILE_SIZE);
}
