//! `rubsim simulate`: one nonlinear time integration with contact (physics.md §3),
//! its analysis over a steady window (§4), HDF5 output, three figures, and the summary
//! the binary prints as a table or JSON (`src/cli/simulate.rs`). The model defaults
//! that depend on the case are resolved here and reported.

use anyhow::Context;
use num_complex::Complex64;
use rub_config::dynamics::{InitialState, SimulateSettings};
use rub_config::Case;
use rub_dynamics::{
    analyse, simulate, DriveTorque, EnergyBalance, EquationsOfMotion, FreeSpin, FreeSpinOptions,
    IntegratorOptions, ModelOptions, Recorder, RunAnalysis, SimulationReport, SimulationSettings,
    SpinProfile,
};
use serde::Serialize;

use crate::InputError;

/// Model-dependent defaults, resolved and reported.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ResolvedRun {
    /// Contact stiffness used (N/mⁿ).
    #[serde(rename = "contact_stiffness_n_per_m_n")]
    pub contact_stiffness: f64,
    /// Friction regularisation speed `v_ε` resolved once for the case (m/s; `None`: the
    /// law has none), physics.md §3.
    pub slip_scale_m_per_s: Option<f64>,
    /// Start imperfection ε (rad, physics.md §4.1): `[simulate] start_imperfection_rad`.
    pub start_imperfection_rad: f64,
    /// Default α used when none was given (s/m).
    #[serde(rename = "default_alpha_s_per_m")]
    pub default_alpha: f64,
    /// Simulated time (s).
    #[serde(rename = "duration_s")]
    pub duration: f64,
    /// Analysis window start (s).
    #[serde(rename = "window_start_s")]
    pub window_start: f64,
    /// Sample interval (s).
    #[serde(rename = "sample_interval_s")]
    pub sample_interval: f64,
    /// Sample interval asked for (s): `sample_interval_s` or the model default; larger
    /// than `sample_interval` never, smaller when the 2e6-sample cap raised it.
    #[serde(rename = "sample_interval_requested_s")]
    pub sample_interval_requested: f64,
    /// Relative tolerance: `relative_tolerance`, or resolved from `accuracy`.
    pub relative_tolerance: f64,
    /// `accuracy` as given (the relative accuracy asked of the answers).
    pub accuracy: Option<f64>,
    /// Absolute tolerance (m).
    #[serde(rename = "absolute_tolerance_m")]
    pub absolute_tolerance: f64,
    /// Spin at the start (rad/s).
    #[serde(rename = "start_spin_rad_per_s")]
    pub start_spin: f64,
    /// Basis of the modal reduction (`None`: full model).
    pub reduction_basis: Option<&'static str>,
    /// Coordinates of the reduced model (modes + static vectors).
    pub reduction_coordinates: Option<usize>,
    /// Contact-loaded frequency of the reduction check (rad/s).
    pub reduction_loaded_frequency_rad_per_s: Option<f64>,
    /// Largest contact-receptance error of the reduction up to the contact-loaded frequency.
    pub reduction_error_to_loaded: Option<f64>,
    /// Largest contact-receptance error of the reduction over `[0, cut-off/2]`.
    pub reduction_error_half_band: Option<f64>,
    /// Contact-loaded frequency of the reduced model (rad/s).
    pub reduction_reduced_loaded_frequency_rad_per_s: Option<f64>,
}

/// Everything one run produced.
pub struct RunOutcome {
    /// Recorded rotor stations: `(station (m), x(t) (m), y(t) (m))`.
    pub stations: Vec<(f64, Vec<f64>, Vec<f64>)>,
    /// Resolved defaults.
    pub resolved: ResolvedRun,
    /// Recorded samples.
    pub recorder: Recorder,
    /// Integrator report.
    pub report: SimulationReport,
    /// Steady-window analysis.
    pub analysis: RunAnalysis,
    /// Warnings about silently changed settings (printed and stored in the file).
    pub warnings: Vec<String>,
    /// The free spin's result (`None`: prescribed spin).
    pub free_spin: Option<FreeSpinOutcome>,
}

/// One window of the transient's regime track.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TrackRow {
    /// Window start (s).
    pub start_s: f64,
    /// Window end (s).
    pub end_s: f64,
    /// Mean spin (rad/s).
    pub mean_spin_rad_per_s: f64,
    /// System state.
    pub regime: &'static str,
}

/// What a free-spin run reports beside the lateral analysis (physics.md §6).
#[derive(Debug, Clone, Serialize)]
pub struct FreeSpinOutcome {
    /// Drive model: "none", "constant", "motor", "anemometer".
    pub drive: &'static str,
    /// Polar inertia used (kg·m²).
    pub polar_inertia_kg_m2: f64,
    /// Viscous bearing drag (N·m·s/rad).
    pub bearing_drag_n_m_s_per_rad: f64,
    /// Spin at the start (rad/s).
    pub start_spin_rad_per_s: f64,
    /// Spin at the end (rad/s).
    pub final_spin_rad_per_s: f64,
    /// The drive's own equilibrium without rub or bearing drag (rad/s): the anemometer's
    /// free-running `Ω₀(V)` or the motor's no-load speed; `None` for the other drives.
    pub drive_equilibrium_rad_per_s: Option<f64>,
    /// Energy balance over the run (J).
    pub energy: EnergySummary,
    /// Regime track of the transient (`[spin] track_window_s`), empty when not asked for.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub track: Vec<TrackRow>,
    /// The analysis of every track window (contacts included), for `rubsim sweep`'s
    /// transient mode; not printed.
    #[serde(skip)]
    pub track_analyses: Vec<RunAnalysis>,
    /// Spin where, rising, the track first leaves whirl (rad/s).
    pub transient_jump_up_rad_per_s: Option<f64>,
    /// Spin where, falling, the track first re-enters whirl (rad/s).
    pub transient_jump_down_rad_per_s: Option<f64>,
}

/// [`EnergyBalance`] for output (J).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct EnergySummary {
    /// Work of the drive.
    pub drive_work_j: f64,
    /// Work of the bearing drag (≤ 0).
    pub bearing_work_j: f64,
    /// Work of the contact friction on the spin.
    pub friction_spin_work_j: f64,
    /// Work of the contact friction on the lateral motion.
    pub friction_lateral_work_j: f64,
    /// Work of the normal contact force.
    pub normal_work_j: f64,
    /// Dissipation in the linear dampers (≥ 0).
    pub damper_dissipation_j: f64,
    /// Normal-contact (hysteresis) dissipation.
    pub normal_dissipation_j: f64,
    /// Change of the lateral kinetic energy.
    pub lateral_kinetic_change_j: f64,
    /// Change of the potential energy (structure and gravity).
    pub potential_change_j: f64,
    /// Change of the spin's kinetic energy.
    pub spin_kinetic_change_j: f64,
    /// Change of the contact springs' energy.
    pub contact_elastic_change_j: f64,
    /// Energy change minus all the work: the integration error.
    pub residual_j: f64,
    /// `residual / Σ|terms|`.
    pub relative_residual: f64,
}

impl From<EnergyBalance> for EnergySummary {
    fn from(e: EnergyBalance) -> Self {
        Self {
            drive_work_j: e.drive_work,
            bearing_work_j: e.bearing_work,
            friction_spin_work_j: e.friction_spin_work,
            friction_lateral_work_j: e.friction_lateral_work,
            normal_work_j: e.normal_work,
            damper_dissipation_j: e.damper_dissipation,
            normal_dissipation_j: e.normal_dissipation,
            lateral_kinetic_change_j: e.lateral_kinetic_change,
            potential_change_j: e.potential_change,
            spin_kinetic_change_j: e.spin_kinetic_change,
            contact_elastic_change_j: e.contact_elastic_change,
            residual_j: e.residual,
            relative_residual: if e.scale > 0.0 {
                e.residual / e.scale
            } else {
                0.0
            },
        }
    }
}

impl FreeSpinOutcome {
    /// The `(name, value, unit)` rows of `/simulate/free_spin`.
    pub fn rows(&self) -> Vec<(&'static str, f64, &'static str)> {
        let e = &self.energy;
        vec![
            ("polar_inertia", self.polar_inertia_kg_m2, "kg m^2"),
            ("bearing_drag", self.bearing_drag_n_m_s_per_rad, "N m s/rad"),
            ("start_spin", self.start_spin_rad_per_s, "rad/s"),
            ("final_spin", self.final_spin_rad_per_s, "rad/s"),
            (
                "drive_equilibrium_spin",
                self.drive_equilibrium_rad_per_s.unwrap_or(f64::NAN),
                "rad/s",
            ),
            ("drive_work", e.drive_work_j, "J"),
            ("bearing_work", e.bearing_work_j, "J"),
            ("friction_spin_work", e.friction_spin_work_j, "J"),
            ("friction_lateral_work", e.friction_lateral_work_j, "J"),
            ("normal_work", e.normal_work_j, "J"),
            ("damper_dissipation", e.damper_dissipation_j, "J"),
            ("normal_dissipation", e.normal_dissipation_j, "J"),
            ("lateral_kinetic_change", e.lateral_kinetic_change_j, "J"),
            ("potential_change", e.potential_change_j, "J"),
            ("spin_kinetic_change", e.spin_kinetic_change_j, "J"),
            ("contact_elastic_change", e.contact_elastic_change_j, "J"),
            ("energy_residual", e.residual_j, "J"),
            ("energy_relative_residual", e.relative_residual, "1"),
            (
                "transient_jump_up",
                self.transient_jump_up_rad_per_s.unwrap_or(f64::NAN),
                "rad/s",
            ),
            (
                "transient_jump_down",
                self.transient_jump_down_rad_per_s.unwrap_or(f64::NAN),
                "rad/s",
            ),
        ]
    }
}

/// The drive's name and its own equilibrium speed (rad/s), if it has one.
fn drive_reference(options: &FreeSpinOptions) -> (&'static str, Option<f64>) {
    match options.drive {
        DriveTorque::None => ("none", None),
        DriveTorque::Constant { .. } => ("constant", None),
        DriveTorque::Motor { no_load_speed, .. } => ("motor", Some(no_load_speed)),
        DriveTorque::Anemometer(cup) => ("anemometer", Some(cup.free_running_spin())),
    }
}

/// Physical real coordinates and velocities of the initial state.
fn initial_state(
    case: &Case,
    settings: &SimulateSettings,
    spin: f64,
    contact_stiffness: f64,
    model: &EquationsOfMotion,
    warnings: &mut Vec<String>,
) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let real = case.system.coupled().real_form();
    let contact = &case.system.contacts()[0];
    match settings.initial_state {
        InitialState::Rolling => {
            if spin <= 0.0 {
                return Err(InputError(
                    "simulate.initial_state = \"rolling\" needs a spin > 0 (or use \"rest\")"
                        .into(),
                )
                .into());
            }
            // An anisotropic model has no circular rolling orbit: start from the orbit
            // of its isotropic average (physics.md §2.2 on that model), and say how far
            // the average is from the model.
            let (average, mismatch) = case.system.coupled().isotropic_average();
            if mismatch > 0.0 {
                warnings.push(format!(
                    "simulate.initial_state = \"rolling\": the model is anisotropic, so the \
                     start is the rolling orbit of its isotropic average (x and y supports \
                     averaged, cross-coupled terms dropped), which differs from the model by \
                     {:.3} % (largest entry of K_x − K_y, C_x − C_y or the cross-coupled \
                     terms against the mean); the integration itself uses the anisotropic \
                     model",
                    100.0 * mismatch
                ));
            }
            let form = average.complex_form().map_err(|e| {
                InputError(format!("simulate.initial_state: the rolling orbit needs a complex form ({e}); use initial_state = \"rest\""))
            })?;
            let model = rub_analytic::RubModel::from_form(
                form,
                case.system.contacts(),
                rub_analytic::ContactLaw::Rigid,
            )
            .map_err(|e| {
                InputError(format!(
                    "simulate.initial_state: the rolling orbit ({e}); use initial_state = \"rest\""
                ))
            })?;
            // Contacts 2.. rotated by the start imperfection ε (physics.md §4.1).
            let phases: Vec<f64> = (0..case.system.contacts().len())
                .map(|j| {
                    if j == 0 {
                        0.0
                    } else {
                        settings.start_imperfection
                    }
                })
                .collect();
            let orbit = rub_analytic::rolling_orbit(
                &model,
                spin * contact.radius / contact.clearance,
                &phases,
            )?;
            // Press the orbit into the compliant contact by δ ≈ N/k (linear law).
            let press =
                1.0 + (orbit.normal_force[0].max(0.0) / contact_stiffness) / contact.clearance;
            let pressed: Vec<Complex64> = orbit.coordinates.iter().map(|q| q * press).collect();
            Ok(real.physical_state(&pressed, orbit.precession))
        }
        InitialState::Rest { offset_fraction } => {
            // At rest, every contact displaced along +x by the fraction of its clearance
            // (minimum-norm coordinates, of the reduced model when it is reduced; works
            // for anisotropic models too); contacts 2.. by (1 + ε) times that, ε the start
            // imperfection (physics.md §4.1).
            let target: Vec<f64> = case
                .system
                .contacts()
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    let scale = if j == 0 {
                        1.0
                    } else {
                        1.0 + settings.start_imperfection
                    };
                    offset_fraction * c.clearance * scale
                })
                .collect();
            let displacement = real
                .rest_displacement(&target, model.reduction_basis())
                .ok_or_else(|| {
                    InputError(
                    "simulate.initial_state = \"rest\": the contact stations are not independent"
                        .into(),
                )
                })?;
            Ok((displacement, vec![0.0; real.n_dofs()]))
        }
    }
}

/// What a run tells its caller as it advances (a progress bar, the Python callback).
/// A closure `FnMut(time, spin)` is one that ignores the start.
pub trait RunProgress {
    /// Before the first sample: the simulated time the run ends at (s).
    fn start(&mut self, _end_time: f64) {}
    /// At each uniform sample: its time (s) and spin (rad/s).
    fn sample(&mut self, time: f64, spin: f64);
}

impl<F: FnMut(f64, f64)> RunProgress for F {
    fn sample(&mut self, time: f64, spin: f64) {
        self(time, spin)
    }
}

/// Forwards every call to the recorder and tells `progress` the time and spin of each
/// sample.
struct Reporting<'a> {
    recorder: &'a mut Recorder,
    progress: &'a mut dyn RunProgress,
}

impl rub_dynamics::Observer for Reporting<'_> {
    fn on_start(&mut self, info: &rub_dynamics::RunInfo) {
        self.recorder.on_start(info);
        self.progress.start(info.end_time);
    }
    fn on_sample(&mut self, sample: &rub_dynamics::Sample<'_>) {
        self.recorder.on_sample(sample);
        self.progress.sample(sample.time, sample.spin);
    }
    fn on_event(&mut self, event: &rub_dynamics::ContactEvent) {
        self.recorder.on_event(event);
    }
    fn on_finish(&mut self, report: &SimulationReport) {
        self.recorder.on_finish(report);
    }
}

/// Runs the integration of `case` at `settings`.
pub fn run_case(case: &Case, settings: &SimulateSettings) -> anyhow::Result<RunOutcome> {
    run_case_observed(case, settings, &mut |_: f64, _: f64| {})
}

/// [`run_case`], telling `progress` the end time and the time (s) and spin (rad/s) of
/// every sample.
pub fn run_case_observed(
    case: &Case,
    settings: &SimulateSettings,
    progress: &mut dyn RunProgress,
) -> anyhow::Result<RunOutcome> {
    let spin = settings.spin.ok_or_else(|| {
        InputError(format!(
            "{}: simulate: give spin_rad_per_s or spin_rpm (or --spin-rad-per-s)",
            case.name
        ))
    })?;
    let (start_spin, _, _) = spin.evaluate(0.0);
    let mut spin_scale = match spin {
        SpinProfile::Constant { spin } => spin,
        SpinProfile::Ramp {
            start_spin,
            end_spin,
            ..
        } => start_spin.max(end_spin),
    };
    // A free spin's speed scale (v_ε, sampling) is the larger of its start and its
    // drive's own equilibrium speed.
    if let Some(options) = &case.spin {
        if let Some(reference) = drive_reference(options).1 {
            spin_scale = spin_scale.max(reference);
        }
        if spin_scale <= 0.0 {
            return Err(InputError(format!(
                "{}: spin.mode = \"free\" from rest needs a drive with its own speed (motor or anemometer), or a start spin > 0 in [simulate]",
                case.name
            ))
            .into());
        }
    }
    let scales = rub_config::dynamics::model_scales(case).map_err(|e| InputError(e.to_string()))?;
    let contact_stiffness = case
        .contact_law
        .stiffness
        .unwrap_or(scales.contact_stiffness());
    let default_alpha = scales.alpha();
    let laws = case
        .system
        .contacts()
        .iter()
        .enumerate()
        .map(|(idx, contact)| {
            case.contact_law
                .build(spin_scale, contact.radius, contact_stiffness, default_alpha)
                .map_err(|e| {
                    InputError(format!(
                        "contact_law (contact {idx}, {}): {e}",
                        contact.name
                    ))
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut model = EquationsOfMotion::new(
        &case.system,
        &ModelOptions {
            contact_laws: laws,
            unbalances: settings.unbalances.clone(),
            gravity: settings.gravity,
            spin,
            reduction: settings.reduction,
        },
    )
    .map_err(|e| match e {
        rub_dynamics::DynamicsError::Model(rub_model::ModelError::EmptyReduction {
            cutoff,
            lowest,
        }) => {
            InputError(rub_config::reduction_cutoff_error("simulate", cutoff, lowest).to_string())
        }
        other => InputError(format!("simulate: {other}")),
    })?;
    let duration = settings.duration.unwrap_or(10.0 * scales.decay_time());
    if let (Some(max_step), None) = (settings.max_step, settings.duration) {
        // With duration_s given the loader checked this already.
        rub_config::dynamics::check_max_step(
            "simulate.max_step_s",
            max_step,
            ("the default duration (10 decay times)", duration),
            settings
                .max_steps
                .unwrap_or(IntegratorOptions::default().max_steps),
        )
        .map_err(|e| InputError(e.to_string()))?;
    }
    let window = settings
        .analysis_window
        .unwrap_or(rub_config::dynamics::DEFAULT_WINDOW_FRACTION * duration)
        .min(duration);
    let absolute_tolerance =
        settings
            .absolute_tolerance
            .unwrap_or(rub_config::accuracy::default_absolute_tolerance(
                settings.relative_tolerance,
                scales.min_clearance,
            ));
    let mut warnings: Vec<String> = Vec::new();
    let (displacement, velocity) = initial_state(
        case,
        settings,
        start_spin,
        contact_stiffness,
        &model,
        &mut warnings,
    )?;
    let state = model.state_from_physical(&displacement, &velocity)?;
    // Recorded stations: x(t) = r_x · q(t), y(t) = r_y · q(t) over the physical
    // coordinates; record only the coordinates the rows touch.
    let coupled = case.system.coupled();
    let rows: Vec<(nalgebra::DVector<f64>, nalgebra::DVector<f64>)> = settings
        .record_stations
        .iter()
        .map(|&station| {
            let planar = case
                .system
                .rotor_station_map(station)
                .expect("validated station");
            coupled.real_rows(&planar)
        })
        .collect();
    let indices: Vec<usize> = (0..coupled.n_dofs() * 2)
        .filter(|&idx| rows.iter().any(|(x, y)| x[idx] != 0.0 || y[idx] != 0.0))
        .collect();
    // Stored per sample: time, spin, each contact's state, the recorded coordinates and
    // the station series built from them (x and y).
    let bytes_per_sample = std::mem::size_of::<f64>()
        * (2 + indices.len() + 2 * settings.record_stations.len())
        + std::mem::size_of::<rub_dynamics::ContactState>() * case.system.contacts().len();
    let sampling = settings
        .sampling(
            duration,
            window,
            scales.sample_interval(spin_scale),
            bytes_per_sample,
        )
        .map_err(|e| InputError(e.to_string()))?;
    let sample_interval = sampling.interval;
    let mut recorder = Recorder::new(1, indices.clone());
    let run_settings = SimulationSettings {
        start_time: 0.0,
        end_time: duration,
        integrator: IntegratorOptions {
            method: settings.method,
            spectral_radius: settings.spectral_radius,
            relative_tolerance: settings.relative_tolerance,
            absolute_tolerance,
            sample_interval,
            max_step: settings.max_step.unwrap_or(f64::INFINITY),
            max_steps: settings
                .max_steps
                .unwrap_or(IntegratorOptions::default().max_steps),
            ..IntegratorOptions::default()
        },
    };
    let mut observer = Reporting {
        recorder: &mut recorder,
        progress,
    };
    let (report, free_spin) = match &case.spin {
        None => (
            simulate(&mut model, &state, &run_settings, &mut observer)
                .context("time integration")?,
            None,
        ),
        Some(options) => {
            let mut free = FreeSpin::new(&case.system, model.clone(), *options)
                .map_err(|e| InputError(format!("spin: {e}")))?;
            let full_state = free.initial_state(&state, start_spin)?;
            let run = free
                .simulate(&full_state, &run_settings, &mut observer)
                .context("time integration (free spin)")?;
            let (drive, drive_equilibrium) = drive_reference(options);
            let outcome = FreeSpinOutcome {
                drive,
                polar_inertia_kg_m2: options.polar_inertia,
                bearing_drag_n_m_s_per_rad: options.bearing_damping,
                start_spin_rad_per_s: start_spin,
                final_spin_rad_per_s: run.final_spin,
                drive_equilibrium_rad_per_s: drive_equilibrium,
                energy: run.energy.into(),
                track: Vec::new(),
                track_analyses: Vec::new(),
                transient_jump_up_rad_per_s: None,
                transient_jump_down_rad_per_s: None,
            };
            (run.simulation, Some(outcome))
        }
    };
    let analysis = analyse(
        &recorder,
        model.contact_geometries(),
        model.contact_laws(),
        duration - window,
        duration,
    )
    .context("analysis of the steady window")?;
    let mut free_spin = free_spin;
    if let (Some(outcome), Some(window)) = (free_spin.as_mut(), case.spin_track_window) {
        let analyses = rub_dynamics::track_analyses(
            &recorder,
            model.contact_geometries(),
            model.contact_laws(),
            window,
        )
        .map_err(|e| InputError(format!("spin.track_window_s = {window}: {e}")))?;
        let track: Vec<rub_dynamics::TrackWindow> =
            analyses.iter().map(rub_dynamics::TrackWindow::of).collect();
        outcome.track_analyses = analyses;
        let (up, down) = rub_dynamics::transient_jumps(&track);
        outcome.transient_jump_up_rad_per_s = up;
        outcome.transient_jump_down_rad_per_s = down;
        outcome.track = track
            .iter()
            .map(|w| TrackRow {
                start_s: w.start,
                end_s: w.end,
                mean_spin_rad_per_s: w.mean_spin,
                regime: w.regime.name(),
            })
            .collect();
    }
    let stations = settings
        .record_stations
        .iter()
        .zip(&rows)
        .map(|(&station, (row_x, row_y))| {
            let series = |row: &nalgebra::DVector<f64>| -> Vec<f64> {
                (0..recorder.times.len())
                    .map(|sample| {
                        indices
                            .iter()
                            .enumerate()
                            .map(|(k, &idx)| row[idx] * recorder.coordinates[k][sample])
                            .sum()
                    })
                    .collect()
            };
            (station, series(row_x), series(row_y))
        })
        .collect();
    Ok(RunOutcome {
        stations,
        resolved: ResolvedRun {
            contact_stiffness,
            slip_scale_m_per_s: case.contact_law.slip_speed(),
            start_imperfection_rad: settings.start_imperfection,
            default_alpha,
            duration,
            window_start: duration - window,
            sample_interval,
            sample_interval_requested: sampling.requested,
            relative_tolerance: settings.relative_tolerance,
            accuracy: settings.accuracy,
            absolute_tolerance,
            start_spin,
            reduction_basis: match settings.reduction {
                rub_dynamics::Reduction::Full => None,
                rub_dynamics::Reduction::Modal { basis, .. } => Some(basis.name()),
            },
            reduction_coordinates: model.reduction_check().map(|_| model.n_coordinates()),
            reduction_loaded_frequency_rad_per_s: model
                .reduction_check()
                .and_then(|c| c.loaded_frequency),
            reduction_error_to_loaded: model
                .reduction_check()
                .and_then(|c| c.max_relative_error_to_loaded),
            reduction_error_half_band: model
                .reduction_check()
                .map(|c| c.max_relative_error_half_band),
            reduction_reduced_loaded_frequency_rad_per_s: model
                .reduction_check()
                .and_then(|c| c.reduced_loaded_frequency),
        },
        recorder,
        report,
        analysis,
        warnings: warnings.into_iter().chain(sampling.warning).collect(),
        free_spin,
    })
}

/// Per contact: its regime and the means over the steady window.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ContactSummary {
    pub name: String,
    pub regime: String,
    pub mean_precession_rad_per_s: f64,
    pub rolling_precession_rad_per_s: f64,
    pub slip_ratio: f64,
    pub rho: f64,
    pub contact_fraction: f64,
    pub mean_displacement_m: f64,
    pub mean_normal_force_n: f64,
    pub mean_friction_force_n: f64,
    pub mean_drag_torque_n_m: f64,
    pub mean_spin_torque_n_m: f64,
    pub friction_utilisation: f64,
    pub penetration_to_clearance: f64,
    /// Share of the samples in contact that roll (physics.md §4).
    pub rolling_fraction: f64,
    /// Smallest and largest instantaneous precession over the window (rad/s).
    pub precession_range_rad_per_s: [f64; 2],
    pub spectrum_peak_rad_per_s: f64,
}

/// What `rubsim simulate` prints (`--json`): solver work, regime, per-contact means.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct Summary {
    /// The case, the file and its figures.
    #[serde(flatten)]
    pub written: crate::Written,
    pub solver: String,
    pub switched_at_s: Option<f64>,
    /// `method = "automatic"`: the method chosen and the numbers that decided it.
    pub method_reason: Option<String>,
    pub steps: usize,
    pub rejections: usize,
    pub rhs_calls: usize,
    pub resolved: ResolvedRun,
    /// How `v_ε` was resolved (physics.md §3).
    pub slip_rule: String,
    /// How the relative tolerance was set (given, default, or from `accuracy`).
    pub tolerance_rule: String,
    pub reduction_error: Option<f64>,
    pub mean_spin_rad_per_s: f64,
    pub regime: String,
    pub spin_torque_n_m: f64,
    pub precession_locked: Option<bool>,
    pub phase_second_to_first_deg: Option<f64>,
    pub contacts: Vec<ContactSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub free_spin: Option<FreeSpinOutcome>,
}

/// Integrates `case` at `settings`, analyses the run, writes it to `output` (and the
/// three PNGs beside it), and returns the summary `rubsim simulate` prints with the
/// warnings about settings the run changed (also stored in the file).
pub fn execute(
    case: &Case,
    settings: &SimulateSettings,
    output: &std::path::Path,
    options: &crate::RunOptions,
) -> anyhow::Result<(Summary, Vec<String>)> {
    execute_observed(case, settings, output, options, &mut |_: f64, _: f64| {})
}

/// [`execute`], telling `progress` of the integration's advance (simulated time and
/// spin of every sample); the numbers do not depend on it.
pub fn execute_observed(
    case: &Case,
    settings: &SimulateSettings,
    output: &std::path::Path,
    options: &crate::RunOptions,
    progress: &mut dyn RunProgress,
) -> anyhow::Result<(Summary, Vec<String>)> {
    let outcome = run_case_observed(case, settings, progress)?;
    let names: Vec<String> = case.contact_names();
    let file = options.create_output("simulate", case, output)?;
    let simulation = rub_io::simulate::SimulationOutput {
        contact_names: names.clone(),
        recorder: &outcome.recorder,
        report: &outcome.report,
        analysis: &outcome.analysis,
        decimation: settings.record_decimation,
        stations: &outcome.stations,
        sample_interval: outcome.resolved.sample_interval,
        warnings: outcome.warnings.clone(),
        tolerance_rule: settings.tolerance_rule.clone(),
        resolved: vec![
            (
                "contact_stiffness",
                outcome.resolved.contact_stiffness,
                "N/m^n",
            ),
            (
                "slip_scale",
                outcome.resolved.slip_scale_m_per_s.unwrap_or(f64::NAN),
                "m/s",
            ),
            ("default_alpha", outcome.resolved.default_alpha, "s/m"),
            (
                "start_imperfection",
                outcome.resolved.start_imperfection_rad,
                "rad",
            ),
            ("duration", outcome.resolved.duration, "s"),
            ("window_start", outcome.resolved.window_start, "s"),
            ("sample_interval", outcome.resolved.sample_interval, "s"),
            (
                "sample_interval_requested",
                outcome.resolved.sample_interval_requested,
                "s",
            ),
            (
                "relative_tolerance",
                outcome.resolved.relative_tolerance,
                "1",
            ),
            (
                "accuracy",
                outcome.resolved.accuracy.unwrap_or(f64::NAN),
                "1",
            ),
            (
                "absolute_tolerance",
                outcome.resolved.absolute_tolerance,
                "m",
            ),
            (
                "reduction_loaded_frequency",
                outcome
                    .resolved
                    .reduction_loaded_frequency_rad_per_s
                    .unwrap_or(f64::NAN),
                "rad/s",
            ),
            (
                "reduction_error",
                outcome.report.reduction_error.unwrap_or(f64::NAN),
                "1",
            ),
            (
                "reduction_error_half_band",
                outcome
                    .resolved
                    .reduction_error_half_band
                    .unwrap_or(f64::NAN),
                "1",
            ),
            (
                "reduction_error_to_loaded",
                outcome
                    .resolved
                    .reduction_error_to_loaded
                    .unwrap_or(f64::NAN),
                "1",
            ),
        ],
        free_spin: outcome
            .free_spin
            .as_ref()
            .map(FreeSpinOutcome::rows)
            .unwrap_or_default(),
    };
    rub_io::simulate::write_simulation(&file, &simulation)?;
    let written = file.finish()?;
    let mut files = crate::Written::new(&case.name, &written);
    if options.figures {
        let units = rub_io::figures::Units::from_nondimensional(case.nondimensional);
        let clearances: Vec<f64> = case.system.contacts().iter().map(|c| c.clearance).collect();
        for (suffix, kind) in [("orbit", 0), ("spectrum", 1), ("forces", 2)] {
            let png = crate::figure_beside(&written, &format!("-{suffix}.png"));
            let layout = match kind {
                0 => {
                    rub_io::simulate::orbit_png(&png, &case.name, &simulation, &clearances, units)?
                }
                1 => rub_io::simulate::spectrum_png(&png, &case.name, &simulation, units)?,
                _ => rub_io::simulate::forces_png(&png, &case.name, &simulation, units)?,
            };
            files.add_figure(&png, layout);
        }
    }
    let stats = &outcome.report.stats;
    let summary = Summary {
        written: files,
        solver: format!("{:?}", outcome.report.solver),
        switched_at_s: outcome.report.switched_at,
        method_reason: outcome.report.method_reason.clone(),
        steps: stats.steps,
        rejections: stats.rejections,
        rhs_calls: stats.rhs_calls,
        resolved: outcome.resolved,
        slip_rule: case.contact_law.slip_scale_description(),
        tolerance_rule: settings.tolerance_rule.clone(),
        reduction_error: outcome.report.reduction_error,
        mean_spin_rad_per_s: outcome.analysis.mean_spin,
        regime: outcome.analysis.regime.name().to_string(),
        spin_torque_n_m: outcome.analysis.spin_torque,
        precession_locked: outcome.analysis.precession_locked,
        phase_second_to_first_deg: outcome.analysis.phase_second_to_first.map(f64::to_degrees),
        contacts: outcome
            .analysis
            .contacts
            .iter()
            .zip(&names)
            .zip(case.system.contacts())
            .map(|((analysis, name), contact)| ContactSummary {
                name: name.clone(),
                regime: analysis.regime.name().to_string(),
                mean_precession_rad_per_s: analysis.mean_precession,
                rolling_precession_rad_per_s: -outcome.analysis.mean_spin * contact.radius
                    / analysis.displacement.mean.max(f64::MIN_POSITIVE),
                slip_ratio: analysis.slip_ratio,
                rho: analysis.rolling_ratio,
                contact_fraction: analysis.contact_fraction,
                mean_displacement_m: analysis.displacement.mean,
                mean_normal_force_n: analysis.normal_force.mean,
                mean_friction_force_n: analysis.friction_force.mean,
                mean_drag_torque_n_m: analysis.drag_torque.mean,
                mean_spin_torque_n_m: analysis.spin_torque.mean,
                friction_utilisation: analysis.friction_utilisation,
                penetration_to_clearance: analysis.penetration_ratio,
                rolling_fraction: analysis.rolling_fraction,
                precession_range_rad_per_s: [analysis.precession.min, analysis.precession.max],
                spectrum_peak_rad_per_s: analysis.spectrum_peak.frequency,
            })
            .collect(),
        free_spin: outcome.free_spin.clone(),
    };
    Ok((summary, outcome.warnings))
}
