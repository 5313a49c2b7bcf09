//! The start imperfection (physics.md §4.1) on the centred two-bushing rotor
//! (`configs/study/tb-centred.toml`): the default rotates contact 2 of the rolling start by
//! exactly 1e-6 rad relative to contact 1 and displaces contact 2 of a rest start by
//! `1 + 1e-6` times contact 1's offset; `start_imperfection_rad = 0` gives the exactly
//! symmetric start, bit for bit; the resolved config records the value of both sections.

use rub_config::{parse_case, resolved_toml, Case};
use rub_dynamics::{ContactState, EquationsOfMotion, SpinProfile};
use rub_sweep::StartState;
use std::path::Path;

fn centred(sweep_lines: &str) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/study/tb-centred.toml");
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains("\n[sweep]\n"));
    let text = text.replace("\n[sweep]\n", &format!("\n[sweep]\n{sweep_lines}\n"));
    parse_case(&text).unwrap()
}

/// The contact states of the case's sweep start at its first speed, with `start`.
fn contact_states(case: &Case, start: &StartState) -> Vec<ContactState> {
    let sweep = case.sweep.as_ref().unwrap();
    let spin = sweep.settings.up_speeds[0];
    let sweep_case = rub_config::sweep::sweep_case(case, sweep.slip_reference_spin).unwrap();
    let mut model = EquationsOfMotion::new(
        &sweep_case.system,
        &sweep_case.model_options(SpinProfile::Constant { spin }),
    )
    .unwrap();
    let state = rub_sweep::initial_state(&sweep_case, start, &model, spin).unwrap();
    let mut out = vec![ContactState::default(); model.n_contacts()];
    model.contact_states(0.0, &state, &mut out);
    out
}

fn start_of(case: &Case) -> StartState {
    case.sweep.as_ref().unwrap().settings.start.clone()
}

#[test]
fn the_default_rolling_start_turns_contact_2_by_one_microradian() {
    let case = centred("");
    let states = contact_states(&case, &start_of(&case));
    let symmetric = contact_states(&case, &StartState::Rolling { phases: vec![] });
    let relative = |s: &[ContactState]| (s[1].displacement / s[0].displacement).arg();
    // The symmetric start has both contacts in phase (to rounding of the orbit solve).
    assert!(
        relative(&symmetric).abs() < 1e-14,
        "{}",
        relative(&symmetric)
    );
    // The rigid rolling orbit puts d_j = C_j e^{iφ_j} exactly (f = A⁻¹c, physics.md §2.2),
    // so the measured relative phase is ε; 1e-14 rad is a few ulps of the O(1) orbit
    // coordinates carried through the A⁻¹ solve of a two-contact model.
    let imperfection = relative(&states) - relative(&symmetric);
    assert!(
        (imperfection - 1e-6).abs() < 1e-14,
        "relative contact phase {imperfection:e} rad, want 1e-6"
    );
    // Both contacts still at their clearance: the imperfection is a rotation only.
    for (state, contact) in states.iter().zip(case.system.contacts()) {
        assert!(
            (state.displacement.norm() - contact.clearance).abs() < 1e-12 * contact.clearance,
            "{} vs {}",
            state.displacement.norm(),
            contact.clearance
        );
    }
}

#[test]
fn a_zero_imperfection_is_the_exactly_symmetric_start() {
    let case = centred("start_imperfection_rad = 0.0");
    let start = start_of(&case);
    assert_eq!(start, StartState::Rolling { phases: vec![] });
    let sweep = case.sweep.as_ref().unwrap();
    let spin = sweep.settings.up_speeds[0];
    let sweep_case = rub_config::sweep::sweep_case(&case, sweep.slip_reference_spin).unwrap();
    let model = EquationsOfMotion::new(
        &sweep_case.system,
        &sweep_case.model_options(SpinProfile::Constant { spin }),
    )
    .unwrap();
    let zero = rub_sweep::initial_state(&sweep_case, &start, &model, spin).unwrap();
    let symmetric = rub_sweep::initial_state(
        &sweep_case,
        &StartState::Rolling {
            phases: vec![0.0, 0.0],
        },
        &model,
        spin,
    )
    .unwrap();
    // Bit-identical, not close.
    assert_eq!(
        zero.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        symmetric.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn the_rest_start_offsets_contact_2_by_the_imperfection() {
    let case = centred("rest_perturbation_m = 1.0e-4");
    let case = parse_case(
        &case
            .source
            .replace("start = \"rolling\"", "start = \"rest\""),
    )
    .unwrap();
    assert_eq!(
        start_of(&case),
        StartState::Rest {
            perturbation: 1e-4,
            imperfection: 1e-6,
        }
    );
    let states = contact_states(&case, &start_of(&case));
    let symmetric = contact_states(
        &case,
        &StartState::Rest {
            perturbation: 1e-4,
            imperfection: 0.0,
        },
    );
    // Minimum-norm displacement onto the two contact maps: exact to the rounding of a 2×2
    // Gram solve, a few ulps of 1e-4 m.
    assert!((symmetric[0].displacement.re - 1e-4).abs() < 1e-17);
    assert!((symmetric[1].displacement.re - 1e-4).abs() < 1e-17);
    assert!((states[0].displacement.re - 1e-4).abs() < 1e-17);
    let ratio = states[1].displacement.re / states[0].displacement.re;
    assert!((ratio - 1.0 - 1e-6).abs() < 1e-12, "{ratio}");
}

#[test]
fn the_resolved_config_records_the_default_of_both_sections() {
    let case = centred("");
    assert_eq!(case.sweep.as_ref().unwrap().start_imperfection, 1e-6);
    assert_eq!(case.simulate.as_ref().unwrap().start_imperfection, 1e-6);
    let resolved = resolved_toml(&case);
    // `[simulate]` comes before `[sweep]` in the resolved file: one line in each.
    let simulate = resolved.find("[simulate]").unwrap();
    let sweep = resolved.find("[sweep]").unwrap();
    let key = "start_imperfection_rad = ";
    let lines: Vec<usize> = resolved.match_indices(key).map(|(at, _)| at).collect();
    for &at in &lines {
        let value = resolved[at + key.len()..].lines().next().unwrap();
        assert_eq!(value.parse::<f64>(), Ok(1e-6), "{value}");
    }
    assert_eq!(lines.len(), 2, "{resolved}");
    assert!(simulate < lines[0] && lines[0] < sweep && sweep < lines[1]);
    assert_eq!(
        rub_config::recorded_sweep_imperfection(&resolved),
        Some(1e-6)
    );
}
