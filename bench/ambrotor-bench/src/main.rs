//! `ambrotor-bench`: the ambrotor side of `bench/harness.py` (protocol and spec: bench/README.md).
//!
//! ```text
//! ambrotor-bench modal    --model FILE.toml --repeat N --speed-hz F --modes K --min-freq-hz F
//! ambrotor-bench campbell --model FILE.toml --repeat N --speed-min-hz F --speed-max-hz F --n-speeds S --modes K --min-freq-hz F
//! ambrotor-bench frf      --model FILE.toml --repeat N --speed-hz F --freq-min-hz F --freq-max-hz F --n-freq F --input-z Z --output-z Z
//! ambrotor-bench care     --model FILE.json --repeat N
//! ambrotor-bench runup    --model FILE.toml --repeat N [--tables EXTRA.toml] [--controller pid|lq|lqg]
//! ```
//!
//! Each prints one JSON object on stdout: one untimed warm-up call, then N calls timed with
//! `std::time::Instant`. Threads: rayon's global pool (`RAYON_NUM_THREADS`), faer sequential
//! inside (`Par::Seq`); parallel work is over speeds (Campbell) and frequencies (FRF).

mod model;
mod rotordyn;

use ambrotor::fe::{dof, Dof, FeModel};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "ambrotor-bench", about = "ambrotor side of bench/harness.py")]
struct Cli {
    #[command(subcommand)]
    case: Case,
}

#[derive(clap::Args)]
struct Common {
    /// Rotor TOML file (JSON for care).
    #[arg(long)]
    model: String,
    /// Timed runs after one untimed warm-up.
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    /// Skip the untimed references (modal, campbell): the harness times whole processes so.
    #[arg(long)]
    no_references: bool,
}

#[derive(Subcommand)]
enum Case {
    /// Lateral frequencies at one speed.
    Modal {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        speed_hz: f64,
        #[arg(long)]
        modes: usize,
        #[arg(long)]
        min_freq_hz: f64,
    },
    /// Lateral frequencies at S speeds.
    Campbell {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        speed_min_hz: f64,
        #[arg(long)]
        speed_max_hz: f64,
        #[arg(long)]
        n_speeds: usize,
        #[arg(long)]
        modes: usize,
        #[arg(long)]
        min_freq_hz: f64,
    },
    /// |x_out / F_x,in| of the full FE model.
    Frf {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        speed_hz: f64,
        #[arg(long)]
        freq_min_hz: f64,
        #[arg(long)]
        freq_max_hz: f64,
        #[arg(long)]
        n_freq: usize,
        #[arg(long)]
        input_z: f64,
        #[arg(long)]
        output_z: f64,
    },
    /// The continuous algebraic Riccati equation.
    Care {
        #[command(flatten)]
        common: Common,
    },
    /// The run-up of `ambrotor simulate ROTOR runup` (nonlinear multibody EROM, nonlinear AMBs,
    /// discrete controller at 10 kHz), one controller.
    Runup {
        #[command(flatten)]
        common: Common,
        /// Extra tables appended to the rotor file (backup bearings, unbalance, [runup]).
        #[arg(long)]
        tables: Option<String>,
        #[arg(long, default_value = "lqg")]
        controller: String,
    },
}

const CASES: [&str; 5] = ["modal", "campbell", "frf", "care", "runup"];

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => vec![],
        1 => vec![a],
        _ => (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// One untimed warm-up call, then `repeat` timed ones; the last result and the times.
fn timed<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<(T, Vec<f64>)> {
    let mut out = f()?;
    let mut times = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        let t0 = Instant::now();
        out = f()?;
        times.push(t0.elapsed().as_secs_f64());
    }
    Ok((out, times))
}

struct Output {
    times: Vec<f64>,
    result: Value,
    method: String,
    excluded: &'static str,
    info: Value,
}

fn rotordynamics(common: &Common, sweep: rotordyn::Sweep, modal: bool) -> Result<Output> {
    let (spec, resectioned) = model::load(&common.model)?;
    let n_dof = 4 * model::peer_nodes(&spec).len();
    let (freqs, times) = timed(common.repeat, || rotordyn::frequencies(&spec, &sweep))?;
    let refs = if common.no_references {
        None
    } else {
        Some(rotordyn::references(&spec, &sweep, &freqs)?)
    };
    let basis = rotordyn::estimate_basis(&sweep);
    let mut result = if modal {
        json!({"speed_hz": sweep.speeds_hz[0], "frequencies_hz": freqs[0]})
    } else {
        json!({"speeds_hz": sweep.speeds_hz, "frequencies_hz": freqs})
    };
    if let Some(refs) = &refs {
        result["dense_reference_max_rel_err"] = json!(refs.dense_max_rel_err);
        result["dense_reference_speeds_hz"] = json!(refs.speeds_hz);
        result["exact_reduction_max_rel_err"] = json!(refs.exact_reduction_max_rel_err);
    }
    result["n_dof"] = json!(n_dof);
    result["basis_plane_modes"] = json!(basis);
    let method = format!(
        "timed: FE assembly (FeModel::new), the {basis} lowest undamped plane modes \
         (ReducedRotor::new: dense below 100 plane DOF, else shift-invert subspace iteration on the \
         banded matrices), then ReducedRotor::roots_along: eigenvalues only of the reduced \
         first-order matrix (real symmetric / Hermitian for undamped rotors) refined by Newton on the \
         full banded FE matrices, and for undamped rotors followed from speed to speed (a few banded \
         L D L^T a root, completeness checked by their inertia){}, {} speed(s), one thread; K lowest \
         above min per speed; references untimed: exact reduction (all plane modes) and dense \
         eigenvalues of the full {}x{} first-order matrix{}",
        if resectioned { "; shaft re-sectioned to the peers' mesh" } else { "" },
        sweep.speeds_hz.len(),
        2 * n_dof,
        2 * n_dof,
        match &refs {
            Some(r) if r.exact_reduction_max_rel_err.is_none() => " (exact reduction skipped above 400 DOF)",
            _ => "",
        }
    );
    Ok(Output {
        times,
        result,
        method,
        excluded: "first call, reading the rotor file",
        info: json!({"reference_s": refs.as_ref().map(|r| r.seconds)}),
    })
}

#[allow(clippy::too_many_arguments)]
fn frf(
    common: &Common,
    speed_hz: f64,
    freq_min_hz: f64,
    freq_max_hz: f64,
    n_freq: usize,
    input_z: f64,
    output_z: f64,
) -> Result<Output> {
    let (spec, resectioned) = model::load(&common.model)?;
    let probe = FeModel::new(&spec);
    let (n_in, n_out) = (
        model::node_at(&probe, input_z)?,
        model::node_at(&probe, output_z)?,
    );
    let freqs_hz = linspace(freq_min_hz, freq_max_hz, n_freq);
    let omegas: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * PI * f).collect();
    let speed = 2.0 * PI * speed_hz;
    let (h, times) = timed(common.repeat, || {
        let model = FeModel::new(&spec);
        Ok(model.receptance(speed, dof(n_in, Dof::X), dof(n_out, Dof::X), &omegas)?)
    })?;
    let n_dof = probe.n_dof();
    Ok(Output {
        times,
        result: json!({
            "speed_hz": speed_hz,
            "frequencies_hz": freqs_hz,
            "magnitude": h.magnitude(),
            "input_node": n_in,
            "output_node": n_out,
            "n_dof": n_dof,
        }),
        method: format!(
            "timed: FE assembly (FeModel::new) and FeModel::receptance: band LU with partial \
             pivoting of D = K - w^2 M + i w (C + Omega G) ({n_dof} DOF, 7+7 diagonals) per \
             frequency, {n_freq} frequencies in parallel over rayon, one input, no modal truncation{}",
            if resectioned { "; shaft re-sectioned to the peers' mesh" } else { "" }
        ),
        excluded: "first call, reading the rotor file",
        info: json!({}),
    })
}

fn care(common: &Common) -> Result<Output> {
    let text = std::fs::read_to_string(&common.model)
        .with_context(|| format!("reading {}", common.model))?;
    let doc: Value = serde_json::from_str(&text).context("care problem JSON")?;
    for key in ["A", "B", "Q", "R"] {
        if !doc[key].is_array() {
            bail!("{}: no matrix {key}", common.model);
        }
    }
    let mat = |key: &str| -> Result<faer::Mat<f64>> {
        let rows = doc[key]
            .as_array()
            .with_context(|| format!("{key} is not a matrix"))?;
        let r = rows.len();
        let c = rows
            .first()
            .and_then(|x| x.as_array())
            .map_or(0, |x| x.len());
        let mut m = faer::Mat::zeros(r, c);
        for (i, row) in rows.iter().enumerate() {
            let row = row
                .as_array()
                .with_context(|| format!("{key}[{i}] is not a row"))?;
            if row.len() != c {
                bail!("{key}: ragged rows");
            }
            for (j, v) in row.iter().enumerate() {
                m[(i, j)] = v
                    .as_f64()
                    .with_context(|| format!("{key}[{i}][{j}] is not a number"))?;
            }
        }
        Ok(m)
    };
    let (a, b, q, r) = (mat("A")?, mat("B")?, mat("Q")?, mat("R")?);
    let (care, times) = timed(common.repeat, || {
        Ok(ambrotor::linalg::care::Care::solve(
            a.as_ref(),
            b.as_ref(),
            q.as_ref(),
            r.as_ref(),
        )?)
    })?;
    // The harness's residual: ‖res‖F / (‖AᵀX‖F + ‖XA‖F + ‖X B R⁻¹ Bᵀ X‖F + ‖Q‖F), untimed.
    let x = &care.x;
    let atx = a.transpose() * x;
    let xa = x * &a;
    let xbk = x * &b * &care.k;
    let res = &atx + &xa - &xbk + &q;
    let residual = res.norm_l2() / (atx.norm_l2() + xa.norm_l2() + xbk.norm_l2() + q.norm_l2());
    let closed = &a - &b * &care.k;
    let cl_max = ambrotor::linalg::balance::balanced_eigenvalues(closed.as_ref())
        .map(|e| e.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
        .unwrap_or(f64::NAN);
    Ok(Output {
        times,
        result: json!({
            "residual": residual,
            "x_fro_norm": x.norm_l2(),
            "closed_loop_max_real": cl_max,
            "n": a.nrows(),
        }),
        method: "timed: ambrotor::linalg::care::Care::solve (scaled Hamiltonian matrix sign function + Newton-Kleinman)".into(),
        excluded: "first call, reading the JSON",
        info: json!({"iterations": care.iterations, "newton_steps": care.newton_steps}),
    })
}

fn runup(common: &Common, tables: &Option<String>, controller: &str) -> Result<Output> {
    use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation};
    let mut text = std::fs::read_to_string(&common.model)
        .with_context(|| format!("reading {}", common.model))?;
    if let Some(t) = tables {
        text += "\n";
        text += &std::fs::read_to_string(t).with_context(|| format!("reading {t}"))?;
    }
    let spec = ambrotor::input::parse_rotor(&text, &common.model)?;
    let model = FeModel::new(&spec);
    let mut sim = Simulation::new(&spec, &model, SignalChain::default())?;
    let kind = match controller {
        "pid" => ControllerKind::Pid,
        "lq" => ControllerKind::Lq,
        "lqg" => ControllerKind::Lqg,
        other => bail!("unknown controller {other}"),
    };
    let opt = sim.options(Scenario::Runup);
    let mut ctrl = sim.controller(kind)?;
    let (r, times) = timed(common.repeat, || Ok(sim.run(&mut ctrl, &opt, |_, _| {})?))?;
    let s = sim.summary(kind, &opt, &r);
    Ok(Output {
        times,
        result: json!({
            "touchdown": s.touchdown,
            "current_saturated": s.current_saturated,
            "max_displacement_m": s.max_displacement_m,
            "passed_critical_speeds_hz": s.passed_critical_speeds_hz,
            "diverged_at_s": s.diverged_at_s,
        }),
        method: format!(
            "timed: ambrotor::sim::Simulation::run, {} controller at 10 kHz, {} samples, RK4 {}/{} steps per sample (free/near contact)",
            controller, r.steps, r.substeps, r.substeps_contact
        ),
        excluded: "first call, reading the file, the control design (closedloop::design and the gain schedule)",
        info: json!({"duration_s": opt.duration_s, "steps": r.steps, "inner_step_s": r.inner_step_s}),
    })
}

fn run(case: &Case) -> Result<(Output, &'static str)> {
    Ok(match case {
        Case::Modal {
            common,
            speed_hz,
            modes,
            min_freq_hz,
        } => {
            let sweep = rotordyn::Sweep {
                speeds_hz: vec![*speed_hz],
                modes: *modes,
                min_freq_hz: *min_freq_hz,
            };
            (rotordynamics(common, sweep, true)?, "modal")
        }
        Case::Campbell {
            common,
            speed_min_hz,
            speed_max_hz,
            n_speeds,
            modes,
            min_freq_hz,
        } => {
            if *n_speeds == 0 {
                bail!("--n-speeds must be at least 1");
            }
            let sweep = rotordyn::Sweep {
                speeds_hz: linspace(*speed_min_hz, *speed_max_hz, *n_speeds),
                modes: *modes,
                min_freq_hz: *min_freq_hz,
            };
            (rotordynamics(common, sweep, false)?, "campbell")
        }
        Case::Frf {
            common,
            speed_hz,
            freq_min_hz,
            freq_max_hz,
            n_freq,
            input_z,
            output_z,
        } => (
            frf(
                common,
                *speed_hz,
                *freq_min_hz,
                *freq_max_hz,
                *n_freq,
                *input_z,
                *output_z,
            )?,
            "frf",
        ),
        Case::Care { common } => (care(common)?, "care"),
        Case::Runup {
            common,
            tables,
            controller,
        } => (runup(common, tables, controller)?, "runup"),
    })
}

fn main() {
    let first = std::env::args().nth(1).unwrap_or_default();
    if !first.starts_with('-') && !first.is_empty() && !CASES.contains(&first.as_str()) {
        eprintln!("unknown case {first}");
        std::process::exit(2);
    }
    let cli = Cli::parse();
    faer::set_global_parallelism(faer::Par::Seq);
    match run(&cli.case) {
        Ok((out, case)) => {
            let obj = json!({
                "case": case,
                "program": "ambrotor",
                "version": ambrotor_version(),
                "times_s": out.times,
                "result": out.result,
                "excluded": out.excluded,
                "method": out.method,
                "threads": rayon::current_num_threads(),
                "info": out.info,
            });
            println!("{obj}");
        }
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            std::process::exit(1);
        }
    }
}

/// The library's version: the `[package] version` of the root Cargo.toml, read at build time
/// (this crate's own `CARGO_PKG_VERSION` is not the library's).
fn ambrotor_version() -> &'static str {
    const ROOT_MANIFEST: &str = include_str!("../../../Cargo.toml");
    ROOT_MANIFEST
        .lines()
        .skip_while(|l| l.trim() != "[package]")
        .find_map(|l| l.trim().strip_prefix("version = "))
        .map_or("unknown", |v| v.trim_matches('"'))
}
