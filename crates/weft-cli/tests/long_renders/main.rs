//! Long renders, end to end, as docs/long-renders.md describes them:
//! interrupt and resume (SIGINT, SIGKILL), refused checkpoints, tiles and crops merged back,
//! seed-offset batches merged, and `--time` budgets.
//!
//! Every image is read back from its EXR "part" (R, G, B as f32, `spp` as u32) and compared
//! bit for bit where docs/long-renders.md promises bit-identity. Images are small so the whole file runs
//! in seconds in release on two cores; every test writes its own scratch files.

mod batches;
mod budget;
#[path = "../common/mod.rs"]
mod common;
mod interrupt;
mod parts;
mod refusals;
mod run;
mod splat;
mod tiles;

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::{Run, scratch, spawn_weft};
use parts::*;
use run::*;

/// The Cornell box: no assets, cheap, and noisy enough (diffuse walls, a glass ball) that
/// different samples give different pixels.
pub(crate) const CORNELL: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.xml");

/// Generous bound on how long one step of a test may wait for a process.
pub(crate) const PATIENCE: Duration = Duration::from_secs(120);
