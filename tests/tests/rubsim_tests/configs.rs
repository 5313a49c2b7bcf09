//! Every file in `configs/` parses and validates; every file in `configs/bad/`
//! is refused with exactly the message its first line states.

use std::path::{Path, PathBuf};

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "toml"))
        .collect();
    files.sort();
    files
}

fn configs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs")
}

/// Every `.toml` under `configs/` except the refused corpus in `configs/bad/`.
fn reference_configs() -> Vec<PathBuf> {
    let mut files = files_in(&configs_dir());
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(configs_dir())
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.is_dir() && path.file_name().is_some_and(|n| n != "bad"))
        .collect();
    subdirs.sort();
    for dir in subdirs {
        files.extend(files_in(&dir));
    }
    files
}

#[test]
fn every_reference_config_validates() {
    let files = reference_configs();
    assert!(
        files.len() >= 5,
        "expected the reference configs, found {files:?}"
    );
    for file in files {
        let case =
            rub_config::load_case(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        // The resolved TOML round-trips to the same model.
        let again = rub_config::parse_case(&rub_config::resolved_toml(&case))
            .unwrap_or_else(|e| panic!("{} resolved: {e}", file.display()));
        assert_eq!(again.system, case.system, "{}", file.display());
        assert_eq!(again.modes, case.modes, "{}", file.display());
        assert_eq!(again.regions, case.regions, "{}", file.display());
    }
}

#[test]
fn every_bad_config_gets_its_stated_message() {
    let files = files_in(&configs_dir().join("bad"));
    assert!(files.len() >= 15, "the bad corpus shrank: {}", files.len());
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let expected = text
            .lines()
            .next()
            .and_then(|line| line.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: first line must be `# expect: ...`", file.display()));
        match rub_config::parse_case(&text) {
            Ok(_) => panic!("{}: accepted, expected `{expected}`", file.display()),
            Err(error) => assert_eq!(error.to_string(), expected, "{}", file.display()),
        }
    }
}

#[test]
fn spin_in_rpm_and_rad_per_s_agree() {
    let base = rub_config::DEFAULT_CASE;
    let rad = rub_config::parse_case(&base.replace(
        "spin_max_rad_per_s = 0.05",
        "spin_max_rad_per_s = 104.71975511965977",
    ))
    .unwrap();
    let rpm =
        rub_config::parse_case(&base.replace("spin_max_rad_per_s = 0.05", "spin_max_rpm = 1000.0"))
            .unwrap();
    let (a, b) = (rad.modes.spin_max.unwrap(), rpm.modes.spin_max.unwrap());
    assert!((a - b).abs() < 1e-12 * a, "{a} vs {b}");
}

#[test]
fn the_default_case_is_the_reference_black_case_a() {
    // configs/black-case-a.toml and rub-analytic's reference problem are one case: the
    // same model, to the bit, and the same contact law of the simulations.
    use rub_analytic::reference::{
        single_contact_system, BLACK_CASE_A, BLACK_CASE_A_CONTACT_ALPHA,
        BLACK_CASE_A_CONTACT_STIFFNESS,
    };
    let case = rub_config::parse_case(rub_config::DEFAULT_CASE).unwrap();
    assert_eq!(case.system, single_contact_system(&BLACK_CASE_A).unwrap());
    let law = case.contact_law;
    assert_eq!(law.stiffness, Some(BLACK_CASE_A_CONTACT_STIFFNESS));
    assert_eq!(law.exponent, 1.0);
    assert_eq!(
        law.damping,
        Some(rub_dynamics::NormalDamping::FixedAlpha {
            alpha: BLACK_CASE_A_CONTACT_ALPHA
        })
    );
}

#[test]
fn black_case_a_pinned_frequency_is_sqrt_2_5() {
    let case = rub_config::parse_case(rub_config::DEFAULT_CASE).unwrap();
    let pinned = case.system.coupled().complex_form().unwrap().pinned();
    let modes = rub_model::complex_modes(&pinned, 0.0).unwrap();
    // Undamped pinned frequency √((k_r + k_s)/(m_r + m_s)) = √2.5; the eigenvalue carries
    // damping ζ_p = (c_r + c_s)/(2√((k_r + k_s)(m_r + m_s))) ≈ 0.0158, so compare |λ| (undamped natural
    // frequency of a single-dof mode is exactly |λ|).
    let forward = modes
        .iter()
        .find(|m| m.direction == rub_model::WhirlDirection::Forward)
        .unwrap();
    assert!(
        (forward.eigenvalue.norm() - 2.5_f64.sqrt()).abs() < 1e-12,
        "{}",
        forward.eigenvalue
    );
    let zeta = 0.1 / (2.0 * (5.0_f64 * 2.0).sqrt());
    assert!((forward.damping_ratio - zeta).abs() < 1e-12);
}

/// `simulate` may raise `sample_interval_s` to `duration / 2e6`;
/// the raise comes with a warning naming both intervals, the interval
/// asked for is kept (written to the file as `resolved/sample_interval_requested`),
/// and a run that would store more than 2 GB of samples is refused.
#[test]
fn simulate_sampling_cap_warns_and_stored_bytes_are_bounded() {
    let case = rub_config::load_case(&configs_dir().join("black-case-a.toml")).unwrap();
    let settings = case.simulate.expect("black-case-a has [simulate]");
    // As given (0.05 s over 600 s: 12001 samples): unchanged, no warning.
    let kept = settings.sampling(600.0, 240.0, 1.0, 100).unwrap();
    assert_eq!((kept.interval, kept.requested), (0.05, 0.05));
    assert_eq!(kept.warning, None);
    // 1e6 s at 0.05 s would be 2e7 samples: raised to 1e6 / 2e6 = 0.5 s, with a warning.
    let raised = settings.sampling(1e6, 240.0, 1.0, 100).unwrap();
    assert_eq!((raised.interval, raised.requested), (0.5, 0.05));
    assert_eq!(
        raised.warning.as_deref(),
        Some(
            "simulate.sample_interval_s = 0.05 s raised to duration_s / 2e6 = 0.5 s: \
             at most 2e6 samples are stored"
        )
    );
    // 12001 samples x 200 kB = 2.4 GB: refused with the numbers.
    let error = settings.sampling(600.0, 240.0, 1.0, 200_000).unwrap_err();
    assert_eq!(
        error.to_string(),
        "simulate: would store 12001 samples x 200000 bytes = 2.4002 GB, more than the 2 GB \
         limit: raise sample_interval_s, shorten duration_s or record fewer stations"
    );
}
