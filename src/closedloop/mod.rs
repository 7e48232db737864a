//! The closed loop (paper §5-6): the augmented system of eq. 30-33, PID gain tuning, LQ and LQG,
//! and the closed-loop analyses (Campbell with damping, responses at the critical speeds,
//! ISO 14839-3 sensitivity).

pub mod analysis;
mod augmented;
pub mod cross_coupling;
mod design;
pub mod equivalent;
pub mod gravity;
pub mod loop_check;
mod lq;
pub mod lqg;
pub mod modal_plant;
pub mod radial;
pub mod rejection;
pub mod sampled_loop;
pub mod schedule;
pub mod thrust;
mod tuning;

pub use augmented::{axes, Augmented, Axis, AxisPath};
pub use design::api617_crossings;
pub use design::whole_campbell;
pub use design::whole_rotor;
pub use design::AmbCampbell;
pub use design::MachineCriticals;
pub use design::{
    crossings, design, gain_notes, lqg_sensitivity, Acceptance, AxisVerdict, ClosedLoopCritical,
    ControllerVerdict, CriticalSpeeds, Design, DesignError, DesignOptions, Designer, DspLaw,
    GainTable, LoopController, LoopParts, LqgRigidChange, PeakReduction, Remedy, Response,
    ResponseKind, SampledCase, SpeedPoint, UnbalancePeak, VibrationDesign, WeightChoice,
    WholeRotor,
};
pub use design::{design_of_synthesis, synthesis_on, SynthesisStage};
pub use design::{DesignAnalyses, LqAsBuilt, LqgRecipe, Synthesis};
pub use lq::{design_lq, elastic_weights, lq_problem, lqg_closed, LqDesign};
pub use thrust::{StepResponse, ThrustAxis};
pub use tuning::{pids_for, tune, TuningError};
