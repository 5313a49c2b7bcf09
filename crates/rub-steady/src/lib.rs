//! Steady whirl and whip of the *compliant* contact model the integrator uses, their
//! stability, and their branches in spin (docs/analytic.md, "Steady solutions
//! of the compliant model").
//!
//! For an isotropic rotor and stator, circular whirl and whip at precession `ω` are
//! equilibria of the equations of motion in the frame rotating at `ω`
//! ([`SteadyModel`]): the residual is `rub_dynamics`' own right-hand side, so the
//! normal law, its clipping and the regularised friction are the integrator's, not a
//! copy. Starts come from the rigid or linearly compliant solutions of `rub_analytic`;
//! [`solve_steady`] converges them, [`stability()`] linearises about them,
//! [`trace_branches`] continues every branch in spin (pseudo-arclength, folds, Hopf
//! points) and predicts jump-up, jump-down and the spin intervals where stable branches
//! coexist. Beyond isotropy (anisotropic supports, gravity, unbalance) steady motions
//! are periodic orbits: [`PeriodicModel`] and [`solve_periodic`] find them by shooting,
//! [`floquet()`] gives their multipliers and [`trace_periodic`] continues them in spin.
//!
//! Units SI; the sign convention is physics.md §1's. No IO, no printing.

pub mod branches;
mod contact_rows;
pub mod continuation;
pub mod convergence;
pub mod coulomb;
pub mod criticality;
pub mod error;
pub mod floquet;
pub mod model;
pub mod parameter;
pub mod periodic;
pub mod periodic_branch;
pub mod periodic_family;
pub mod relative;
pub mod rigid;
mod shooting;
pub mod solution;
pub mod stability;

pub use branches::{
    nearest_in_spin, phase_degrees, solutions_at, stable_segments, stable_solutions_at, stop_name,
    trace_branch, trace_branches, Branch, BranchPoint, BranchReport, BranchRequest, Criticality,
    Fold, Hopf, JumpKind, PredictedJump, RealCrossing, Seed, SegmentEnd, StableSegment,
    NARROWEST_SEGMENT,
};
pub use continuation::{
    continue_branch, continue_from, newton, switch_branch, BranchPointLocation, ContinuationPoint,
    ContinuationRun, ContinuationSettings, ContinuationWork, FoldPoint, Jacobians, Problem,
    Signature, StopReason, SwitchedStart, EVENT_STEP_FLOOR,
};
pub use convergence::{
    three_level_branches, verdicts, ConvergenceReport, FlaggedVerdicts, FrictionLevel, LevelReport,
    Verdict, VerdictChange,
};
pub use coulomb::{
    trace_exact_branch, trace_exact_branches, BoundaryKind, CoulombBranch, CoulombContact,
    CoulombModel, CoulombPoint, ExactBranchReport, Transition,
};
pub use criticality::{hopf_criticality, HopfVerdict};
pub use error::{Result, SteadyError};
pub use floquet::{floquet, FloquetStability, MultiplierKind};
pub use model::{SlipScaling, SteadyModel};
pub use parameter::{trace_in_parameter, ParameterBranch};
pub use periodic::{
    solve_periodic, Forcing, PeriodicModel, PeriodicOptions, PeriodicOrbit,
    DEFAULT_STEPS_PER_PERIOD,
};
pub use periodic_branch::{
    trace_periodic, trace_periodic_in, OrbitFamily, PeriodicBifurcation, PeriodicBranch,
    PeriodicJump, PeriodicSegment,
};
pub use periodic_family::{
    homotopy_to_model, trace_autonomous, trace_periodic_over, HomotopyOutcome, PeriodicFamily,
    SeededPeriodicBranch,
};
pub use relative::{
    find_hopf, solve_relative, AmplitudeProblem, HopfPoint, RelativeModel, RelativeOrbit,
};
pub use rigid::{
    rigid_points, ConstrainedLinearisation, RigidContactModel, RigidKinematics, RigidPoint,
    RigidSolution, RIGID_POINTS_PER_BAND,
};
pub use solution::{
    describe, matched_analytic_model, orbit_state, rolling_forces, scaled_settings, slip_margin,
    solve_steady, ContactRegime, SolutionRegime, SteadyContact, SteadySolution,
};
pub use stability::{eigenvalues, eigenvector, stability, ContactModeShape, Stability};
