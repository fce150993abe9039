//! Command-line copies of library types, and their conversions: the values of
//! `--output-kind` and `--strategy`, and the `--crop` parser.
//!
//! To be removed. The library types (`weft_render::Output`, `weft_render::Strategy`,
//! `weft_render::Region`) are getting
//! `FromStr` and `Display`, and `clap::ValueEnum` behind a `clap` feature. Then this
//! module is deleted and its uses change:
//! - `render/args.rs`: `--output-kind` and `--strategy` take `Output` and `Strategy`
//!   (`value_enum`), `--crop` takes `Region` through its `FromStr` (no `value_parser`);
//! - `render/plan.rs`: the job records `to_string()` of them instead of `output_name`
//!   and `strategy_name`;
//! - `render/setup.rs`: it reads them back with `parse()` instead of `parse_output` and
//!   `parse_strategy`;
//!
//! The names, the help of each value and the `--crop` messages here are what the command
//! line shows and what this version's checkpoints record; the library's must match them
//! for `--help` and old checkpoints to stay as they are (a test in `render/job.rs` lists
//! the names).

use clap::ValueEnum;
use weft_render::{Output, Region, Strategy};

/// Render output selectable on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Default, PartialEq, Eq)]
pub enum OutputKind {
    /// Radiance.
    #[default]
    Radiance,
    /// First-hit albedo.
    Albedo,
    /// Shading normals.
    Normal,
    /// Thread direction u.
    Thread,
    /// Texture coordinates.
    Uv,
}

/// Direct-light strategy selectable on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Default, PartialEq, Eq)]
pub enum StrategyKind {
    /// Multiple importance sampling.
    #[default]
    Mis,
    /// BSDF sampling only.
    Bsdf,
    /// Light sampling only.
    Light,
}

impl From<OutputKind> for Output {
    fn from(kind: OutputKind) -> Output {
        match kind {
            OutputKind::Radiance => Output::Radiance,
            OutputKind::Albedo => Output::Albedo,
            OutputKind::Normal => Output::Normal,
            OutputKind::Thread => Output::ThreadDirection,
            OutputKind::Uv => Output::Uv,
        }
    }
}

impl From<Output> for OutputKind {
    fn from(output: Output) -> OutputKind {
        match output {
            Output::Radiance => OutputKind::Radiance,
            Output::Albedo => OutputKind::Albedo,
            Output::Normal => OutputKind::Normal,
            Output::ThreadDirection => OutputKind::Thread,
            Output::Uv => OutputKind::Uv,
        }
    }
}

/// The name `--output-kind` takes for `output` (and a checkpoint's job records).
pub fn output_name(output: Output) -> String {
    name(OutputKind::from(output))
}

/// The output `--output-kind NAME` selects.
pub fn parse_output(name: &str) -> Result<Output, String> {
    OutputKind::from_str(name, false).map(Output::from)
}

impl From<StrategyKind> for Strategy {
    fn from(kind: StrategyKind) -> Strategy {
        match kind {
            StrategyKind::Mis => Strategy::Mis,
            StrategyKind::Bsdf => Strategy::BsdfOnly,
            StrategyKind::Light => Strategy::LightOnly,
        }
    }
}

impl From<Strategy> for StrategyKind {
    fn from(strategy: Strategy) -> StrategyKind {
        match strategy {
            Strategy::Mis => StrategyKind::Mis,
            Strategy::BsdfOnly => StrategyKind::Bsdf,
            Strategy::LightOnly => StrategyKind::Light,
        }
    }
}

/// The name `--strategy` takes for `strategy` (and a checkpoint's job records).
pub fn strategy_name(strategy: Strategy) -> String {
    name(StrategyKind::from(strategy))
}

/// The strategy `--strategy NAME` selects.
pub fn parse_strategy(name: &str) -> Result<Strategy, String> {
    StrategyKind::from_str(name, false).map(Strategy::from)
}

/// The name clap gives a value of a `ValueEnum` (none of these skips a variant).
fn name(value: impl ValueEnum) -> String {
    value
        .to_possible_value()
        .map(|p| p.get_name().to_owned())
        .unwrap_or_default()
}

/// Parse `--crop x0,y0,x1,y1`: four whole numbers (spaces around them allowed) with
/// `x0 < x1` and `y0 < y1`. Whether the crop lies within the image is for the caller,
/// which knows the image size.
pub fn parse_crop(s: &str) -> Result<Region, String> {
    let form = "expected x0,y0,x1,y1: four whole numbers, the pixels x0 <= x < x1, y0 <= y < y1 (e.g. 0,0,256,128)";
    let values: Vec<u32> = s
        .split(',')
        .map(|v| v.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}': {form}"))?;
    let [x0, y0, x1, y1] = values[..] else {
        return Err(format!("'{s}': {form}"));
    };
    for (axis, lo, hi) in [("x", x0, x1), ("y", y0, y1)] {
        if lo >= hi {
            return Err(format!(
                "'{s}': {axis}0 ({lo}) must be less than {axis}1 ({hi}): the crop covers {axis}0 <= {axis} < {axis}1"
            ));
        }
    }
    Ok(Region { x0, y0, x1, y1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crops_are_four_increasing_corners() {
        let c = parse_crop("10,20,30,40").unwrap();
        assert_eq!(
            c,
            Region {
                x0: 10,
                y0: 20,
                x1: 30,
                y1: 40
            }
        );
        assert_eq!(parse_crop(" 0 , 0,1 ,1 ").unwrap().to_string(), "0,0,1,1");
        assert_eq!(parse_crop(&c.to_string()).unwrap(), c);
        let form = "expected x0,y0,x1,y1: four whole numbers, the pixels x0 <= x < x1, y0 <= y < y1 (e.g. 0,0,256,128)";
        for s in [
            "",
            "1,2,3",
            "1,2,3,4,5",
            "a,0,1,1",
            "-1,0,1,1",
            "0,0,1.5,1",
            "0 0 1 1",
        ] {
            assert_eq!(parse_crop(s).unwrap_err(), format!("'{s}': {form}"));
        }
        assert_eq!(
            parse_crop("5,0,5,10").unwrap_err(),
            "'5,0,5,10': x0 (5) must be less than x1 (5): the crop covers x0 <= x < x1"
        );
        assert_eq!(
            parse_crop("0,9,10,3").unwrap_err(),
            "'0,9,10,3': y0 (9) must be less than y1 (3): the crop covers y0 <= y < y1"
        );
    }
}
