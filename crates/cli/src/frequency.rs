//! `linearize`, `poles` and `margins`: the frequency-domain commands (argument parsing, IO and printing;
//! the work is in `clusterflex::frequency`).

use crate::{check_out, failed, print_out, write_out, ControlArg, OutputArgs, VariantArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use clusterflex::dynamics::DynamicsError;
use clusterflex::frequency::{
    linear_model_files, linear_model_summary, margins_files, margins_json, margins_table,
    poles_json, poles_table, run_linearize, run_margins, run_poles, LoopCriteria, LoopCriterion,
};
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct LinearizeArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    #[command(flatten)]
    variant: VariantArgs,
    /// Attitude control in the model: PD (loop closed), or open loop.
    #[arg(long, value_enum, default_value_t = ControlArg::Pd)]
    control: ControlArg,
    /// Write linear_model.json, A.csv, B.csv, C.csv, D.csv, states.csv, inputs.csv, outputs.csv here.
    #[arg(long)]
    out: PathBuf,
    /// Write into an existing non-empty --out directory.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
pub(crate) struct PolesArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    #[command(flatten)]
    variant: VariantArgs,
    /// PD: open- and closed-loop poles; off: open-loop poles only.
    #[arg(long, value_enum, default_value_t = ControlArg::Pd)]
    control: ControlArg,
    /// Print the poles as JSON on stdout instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
pub(crate) struct MarginsArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    #[command(flatten)]
    variant: VariantArgs,
    /// Required rigid-body gain margin, both ways, dB.
    #[arg(long, default_value_t = LoopCriteria::default().rigid_gain_margin_db)]
    gain_margin: f64,
    /// Required rigid-body phase margin, degrees.
    #[arg(long, default_value_t = LoopCriteria::default().rigid_phase_margin_deg)]
    phase_margin: f64,
    /// Attenuation for a bending or slosh mode to count as gain-stabilized, dB.
    #[arg(long, default_value_t = LoopCriteria::default().mode_attenuation_db)]
    mode_attenuation: f64,
    /// Required distance of a phase-stabilized mode's phase from −180°, degrees.
    #[arg(long, default_value_t = LoopCriteria::default().mode_phase_margin_deg)]
    mode_phase_margin: f64,
    /// Points of the adaptive frequency grid.
    #[arg(long, default_value_t = LoopCriteria::default().n_points)]
    points: usize,
    /// --out DIR gets margins.json, loop_response.csv, bode.svg, nichols.svg and open_loop.json.
    #[command(flatten)]
    output: OutputArgs,
}

pub(crate) fn linearize(args: &LinearizeArgs) -> Result<()> {
    check_out(&args.out, args.force)?;
    let (vehicle, options) = args.variant.load(&args.vehicle, args.control)?;
    let run =
        run_linearize(&vehicle, &options).with_context(|| failed(&args.vehicle, "linear model"))?;
    print_out(&linear_model_summary(&vehicle, &run.system))?;
    write_out(&args.out, &linear_model_files(&run)?, args.force)
}

pub(crate) fn poles(args: &PolesArgs) -> Result<()> {
    let (vehicle, options) = args.variant.load(&args.vehicle, args.control)?;
    let run =
        run_poles(&vehicle, &options).with_context(|| failed(&args.vehicle, "pole analysis"))?;
    if args.json {
        print_out(&format!(
            "{}\n",
            serde_json::to_string_pretty(&poles_json(&vehicle, &run))?
        ))
    } else {
        print_out(&poles_table(&vehicle, &run))
    }
}

pub(crate) fn margins(args: &MarginsArgs) -> Result<()> {
    args.output.check()?;
    let (vehicle, options) = args.variant.load(&args.vehicle, ControlArg::Pd)?;
    let criteria = LoopCriteria {
        rigid_gain_margin_db: args.gain_margin,
        rigid_phase_margin_deg: args.phase_margin,
        mode_attenuation_db: args.mode_attenuation,
        mode_phase_margin_deg: args.mode_phase_margin,
        n_points: args.points,
    };
    if let Err(DynamicsError::CriterionOutOfRange {
        criterion,
        value,
        allowed,
    }) = criteria.check()
    {
        bail!(
            "{} = {value} is outside the allowed range {allowed}",
            criterion_flag(criterion)
        );
    }
    let run = run_margins(&vehicle, &options, &criteria)
        .with_context(|| failed(&args.vehicle, "margin analysis"))?;
    let files = margins_files(&vehicle, &run)?;
    args.output.emit(
        &margins_json(&vehicle, &run),
        &margins_table(&vehicle, &run),
        || files,
    )
}

/// The flag of [`MarginsArgs`] that sets `criterion`.
fn criterion_flag(criterion: LoopCriterion) -> &'static str {
    match criterion {
        LoopCriterion::RigidGainMargin => "--gain-margin",
        LoopCriterion::RigidPhaseMargin => "--phase-margin",
        LoopCriterion::ModeAttenuation => "--mode-attenuation",
        LoopCriterion::ModePhaseMargin => "--mode-phase-margin",
        LoopCriterion::GridPoints => "--points",
    }
}
