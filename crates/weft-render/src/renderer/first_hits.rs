//! The first stage of a wavefront: the camera rays of a set of samples traced together,
//! in packets (`accel/packet.rs`), before each sample's path starts from its camera ray's
//! hit. The samples' streams, film points and lens numbers are the ones
//! [`Renderer::trace`] draws, and the packet queries give each ray its single-ray hit bit
//! for bit, so every path, and the image, is what it was.

use glam::Vec2;
use weft_core::Ray;

use super::Renderer;
use crate::accel::{PacketScratch, PacketWidth, TriHit};
use crate::rng::SampleStream;

/// The camera rays of some samples and their hits.
pub(super) struct FirstHits {
    width: PacketWidth,
    /// The samples: pixel x, y and sample index, in the order their paths are traced.
    samples: Vec<(u32, u32, u32)>,
    /// The order their camera rays go into packets: by blocks of 4 x 4 pixels, so that a
    /// packet's rays are close together.
    order: Vec<u32>,
    streams: Vec<SampleStream>,
    films: Vec<Vec2>,
    lens: Vec<Vec2>,
    rays: Vec<Ray>,
    hits: Vec<Option<TriHit>>,
    /// The rays and hits in packet order.
    packed: Vec<Ray>,
    packed_hits: Vec<Option<TriHit>>,
    scratch: PacketScratch,
}

impl FirstHits {
    /// For packets of `width`.
    pub(super) fn new(width: PacketWidth) -> FirstHits {
        FirstHits {
            width,
            samples: Vec::new(),
            order: Vec::new(),
            streams: Vec::new(),
            films: Vec::new(),
            lens: Vec::new(),
            rays: Vec::new(),
            hits: Vec::new(),
            packed: Vec::new(),
            packed_hits: Vec::new(),
            scratch: PacketScratch::default(),
        }
    }

    /// The samples to trace next, (x, y, index) in the order of their paths.
    pub(super) fn set(&mut self, samples: impl Iterator<Item = (u32, u32, u32)>) {
        self.samples.clear();
        self.samples.extend(samples);
        self.order.clear();
        self.order.extend(0..self.samples.len() as u32);
        let s = &self.samples;
        self.order.sort_by_key(|&j| {
            let (x, y, index) = s[j as usize];
            (y / 4, x / 4, index, y, x)
        });
    }

    /// The same samples at sample index `index` (their packet order stays).
    pub(super) fn set_index(&mut self, index: u32) {
        self.samples.iter_mut().for_each(|s| s.2 = index);
    }

    /// Draw each sample's film point (`film(x, y, stream)`, the stream's first numbers)
    /// and lens numbers, make its camera ray and trace all of them in packets.
    pub(super) fn trace(
        &mut self,
        r: &Renderer<'_>,
        film: impl Fn(u32, u32, &mut SampleStream) -> Vec2,
    ) {
        let n = self.samples.len();
        self.streams.clear();
        self.films.clear();
        self.lens.clear();
        self.rays.clear();
        for &(x, y, index) in &self.samples {
            let mut s = r.stream(x, y, index);
            let f = film(x, y, &mut s);
            let u_lens = s.next_2d();
            self.rays
                .push(r.scene.camera.ray(f, r.settings.resolution, u_lens));
            self.streams.push(s);
            self.films.push(f);
            self.lens.push(u_lens);
        }
        self.packed.clear();
        self.packed
            .extend(self.order.iter().map(|&j| self.rays[j as usize]));
        self.packed_hits.clear();
        self.packed_hits.resize(n, None);
        (r.scene).intersect_packets(
            self.width,
            &self.packed,
            &mut self.packed_hits,
            &mut self.scratch,
        );
        self.hits.clear();
        self.hits.resize(n, None);
        for (&j, &h) in self.order.iter().zip(&self.packed_hits) {
            self.hits[j as usize] = h;
        }
    }

    /// Sample `j` (in the order of [`FirstHits::set`]): its camera ray, film point, lens
    /// numbers, the ray's hit and its stream after those numbers (a copy, so that the path
    /// keeps it in registers as before).
    #[inline(always)]
    pub(super) fn sample(
        &self,
        j: usize,
    ) -> (Ray, Vec2, Vec2, Option<Option<TriHit>>, SampleStream) {
        (
            self.rays[j],
            self.films[j],
            self.lens[j],
            Some(self.hits[j]),
            self.streams[j].clone(),
        )
    }
}
