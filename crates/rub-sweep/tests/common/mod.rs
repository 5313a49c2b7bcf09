//! Shared fixtures of the sweep tests: Black's reference case A (physics.md §2.1) as a
//! [`SweepCase`] builder whose grid axes may set the friction coefficient and the
//! integrator's step budget, and sweep settings sized for the tests' time budget.

#![allow(dead_code)]

use rub_analytic::SingleContact;
use rub_dynamics::{
    ContactLaw, FrictionLaw, IntegratorOptions, Method, NormalDamping, NormalLaw, Reduction,
};
use rub_model::System;
use rub_sweep::{
    AnalyticSettings, GridPoint, SettleSettings, SpectrumSettings, StartState, SweepCase,
    SweepMode, SweepSettings,
};

/// Black's reference case A, from the analytic crate's reference problems (one
/// definition for every engine's tests).
pub const CASE: SingleContact = rub_analytic::reference::BLACK_CASE_A;
pub const FRICTION: f64 = CASE.friction_coefficient;
pub const CLEARANCE: f64 = CASE.clearance;
pub const RADIUS: f64 = CASE.radius;
/// `k_c = 100 · max(k_r, k_s)` (physics.md §3).
pub const CONTACT_STIFFNESS: f64 = rub_analytic::reference::BLACK_CASE_A_CONTACT_STIFFNESS;
/// Fixed `α` (s/m) of the continuous-rub damping rule.
pub const CONTACT_ALPHA: f64 = rub_analytic::reference::BLACK_CASE_A_CONTACT_ALPHA;
/// The analytic whirl spin window and whip root of physics.md §2.1.
pub const WINDOW_LOW: f64 = rub_analytic::reference::BLACK_CASE_A_SPIN_WINDOW.0;
pub const WINDOW_HIGH: f64 = rub_analytic::reference::BLACK_CASE_A_SPIN_WINDOW.1;
pub const WHIP_ROOT: f64 = rub_analytic::reference::BLACK_CASE_A_WHIP_ROOTS[1];

/// The black-case-a system with friction coefficient `mu`.
pub fn black_system(mu: f64) -> System {
    rub_analytic::reference::single_contact_system(&SingleContact {
        friction_coefficient: mu,
        ..CASE
    })
    .unwrap()
}

/// The black-case-a case with the given friction law and integrator.
pub fn black_case(mu: f64, friction: FrictionLaw, integrator: IntegratorOptions) -> SweepCase {
    SweepCase {
        system: black_system(mu),
        contact_laws: vec![ContactLaw::new(
            NormalLaw {
                stiffness: CONTACT_STIFFNESS,
                exponent: 1.0,
                damping: NormalDamping::FixedAlpha {
                    alpha: CONTACT_ALPHA,
                },
            },
            friction,
        )
        .unwrap()],
        unbalances: vec![],
        gravity: [0.0, 0.0],
        reduction: Reduction::Full,
        integrator,
    }
}

/// Integrator options of the sweeps: Dormand–Prince, `rtol`, `atol = 1e-2 rtol C`.
pub fn integrator(relative_tolerance: f64) -> IntegratorOptions {
    IntegratorOptions {
        method: Method::DormandPrince,
        relative_tolerance,
        absolute_tolerance: 1e-2 * relative_tolerance * CLEARANCE,
        sample_interval: 0.05,
        ..IntegratorOptions::default()
    }
}

/// A cheap builder for the map tests: axis "mu" sets μ (default 0.3), axis "max_steps"
/// the step budget (default 20 million); coarse `tanh` friction (`v_ε = 1e-3`, ≈ 8e-4·ΩR) and
/// `rtol = 1e-6` keep each speed at a few thousand steps.
pub fn cheap_builder(point: &GridPoint) -> rub_sweep::Result<SweepCase> {
    let mu = point.value("mu").unwrap_or(FRICTION);
    let mut options = integrator(1e-6);
    if let Some(budget) = point.value("max_steps") {
        options.max_steps = budget as usize;
    }
    Ok(black_case(
        mu,
        FrictionLaw::Tanh { slip_scale: 1e-3 },
        options,
    ))
}

/// Short stepped settings for the map tests.
pub fn cheap_settings(up: Vec<f64>, down: Vec<f64>) -> SweepSettings {
    SweepSettings {
        up_speeds: up,
        down_speeds: down,
        mode: SweepMode::Stepped(SettleSettings {
            min_settle_time: 10.0,
            max_settle_time: 30.0,
            check_window: 10.0,
            stationarity_tolerance: 1e-3,
        }),
        record_window: 10.0,
        start: StartState::Rolling { phases: vec![] },
        spectrum: SpectrumSettings {
            bins: 32,
            max_frequency: 3.0,
        },
        analytic: AnalyticSettings::default(),
    }
}
