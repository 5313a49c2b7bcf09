//! The fuzz harness: config mutants across every command, ROSS-file mutants and bit
//! flips of a map, each run as a subprocess. A run passes when it ends by itself with
//! exit 0 or 2 and no panic; a signal death, a panic, an exit 1 or any other exit code
//! fails the harness. Each mutant changes one input value (or flips one bit of a map), so
//! an exit 1 traces to that single value: a validator gap, since the value should have
//! been refused with exit 2 and its rule.
//!
//! A fixed seed corpus runs in CI (`RUBSIM_FUZZ_N` mutants of each kind, default 6,
//! seeds 0..N, and the config seeds of [`CONFIG_CORPUS`]); `scripts/fuzz.sh N` runs N of
//! each in a release build. The mutant of a
//! seed never changes, so a failure is reproduced by its seed (printed with it).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common;

/// Longest run of one mutant; a longer one is stopped and counted as slow (a mutant
/// may ask for a long integration: that is allowed, not a failure).
const TIMEOUT: Duration = Duration::from_secs(20);

/// Values put in place of a number.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1e-300",
    "1e300",
    "-1e300",
    "5e-324",
    "1e308",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "123456789012",
    "2",
    "0.5",
    "\"x\"",
    "[]",
    "-0.0",
    "1e-12",
];

/// Values put in place of a string.
const STRINGS: &[&str] = &[
    "\"\"",
    "\"x\\ny\"",
    "\"../../x\"",
    "\"\\u0000\"",
    "1",
    "\"?\"",
];

/// xorshift64*: the mutants' deterministic random numbers.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// The text with one `key = value` line's value replaced (a number by a number
/// mutant, a string by a string mutant); returns the text and what was changed.
fn mutate(text: &str, rng: &mut Rng) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let candidates: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, line)| {
            let line = line.trim_start();
            !line.starts_with('#') && !line.starts_with('[') && line.contains(" = ")
        })
        .map(|(idx, _)| idx)
        .collect();
    let target = candidates[rng.below(candidates.len())];
    let (key, value) = lines[target].split_once(" = ").unwrap();
    let replacement = if value.trim_start().starts_with('"') {
        STRINGS[rng.below(STRINGS.len())]
    } else {
        NUMBERS[rng.below(NUMBERS.len())]
    };
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    out[target] = format!("{key} = {replacement}");
    (
        out.join("\n") + "\n",
        format!("line {}: {key} = {replacement}", target + 1),
    )
}

/// How a run ended.
enum End {
    Code(i32, String),
    Signal(String),
    Slow,
}

/// Runs `rubsim args` in `dir`, stopping it after [`TIMEOUT`].
fn run(args: &[&str], dir: &Path) -> End {
    let stderr_path = dir.join("stderr.txt");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rubsim"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&stderr_path).unwrap())
        .spawn()
        .expect("run rubsim");
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return End::Slow;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stderr = std::fs::read_to_string(&stderr_path).unwrap_or_default();
    match status.code() {
        Some(code) => End::Code(code, stderr),
        None => End::Signal(stderr),
    }
}

/// Config-mutant seeds beyond `0..N` that the CI corpus always runs: mutants a longer
/// run found failing, kept so the fix stays in place (seed 47: `simulate` with
/// `spin_rad_per_s = 123456789012`, an integration no step budget can finish, refused
/// at load by the rule of `rub_config::dynamics::check_spin_span`).
const CONFIG_CORPUS: &[u64] = &[47];

fn mutants() -> u64 {
    std::env::var("RUBSIM_FUZZ_N")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(6)
}

/// Tallies the runs; fails on a signal death, a panic, an exit 1 or an unexpected exit
/// code.
#[derive(Default)]
struct Tally {
    failures: Vec<String>,
    exit_one: Vec<String>,
    slow: Vec<String>,
    runs: usize,
}

impl Tally {
    fn record(&mut self, what: String, end: End) {
        self.runs += 1;
        match end {
            End::Code(code, stderr) if stderr.contains("panicked") => self
                .failures
                .push(format!("{what}: panic, exit {code}: {stderr}")),
            End::Code(0 | 2, _) => {}
            End::Code(1, stderr) => self.exit_one.push(format!(
                "{what}: {}",
                stderr.lines().last().unwrap_or_default()
            )),
            End::Code(code, stderr) => self.failures.push(format!("{what}: exit {code}: {stderr}")),
            End::Signal(stderr) => self
                .failures
                .push(format!("{what}: killed by a signal: {stderr}")),
            End::Slow => self.slow.push(what),
        }
    }

    fn finish(self, kind: &str) {
        eprintln!(
            "fuzz {kind}: {} runs, {} slow (stopped after {:?}), {} exit 1",
            self.runs,
            self.slow.len(),
            TIMEOUT,
            self.exit_one.len()
        );
        for line in self.slow.iter().chain(&self.exit_one) {
            eprintln!("  {line}");
        }
        assert!(
            self.failures.is_empty(),
            "{kind}: {} failures:\n{}",
            self.failures.len(),
            self.failures.join("\n")
        );
        assert!(
            self.exit_one.is_empty(),
            "{kind}: {} runs exit 1 on a single mutated value (a validator gap):\n{}",
            self.exit_one.len(),
            self.exit_one.join("\n")
        );
    }
}

fn dir(name: &str) -> PathBuf {
    common::scratch("fuzz", name)
}

/// Config mutants of the default case, each given to one command (cycling through
/// every command); the sweep runs the cut-down map of the other end-to-end tests.
#[test]
fn config_mutants_never_crash_any_command() {
    let dir = dir("config");
    let small = common::small_config(&dir, "\"contacts[*].friction_coefficient\" = [0.3]");
    let base = std::fs::read_to_string(&small).unwrap();
    // A short `simulate` keeps each run to about a second (the case's 600 s would not).
    let base = base.replacen("duration_s = 600.0", "duration_s = 60.0", 1);
    let base = base.replacen("analysis_window_s = 240.0", "analysis_window_s = 20.0", 1);
    let commands: [&[&str]; 5] = [
        &["modes"],
        &["regions"],
        &["simulate"],
        &["branches"],
        &["sweep", "--quiet", "--threads", "1"],
    ];
    let mut tally = Tally::default();
    let extra = CONFIG_CORPUS.iter().copied().filter(|&s| s >= mutants());
    for seed in (0..mutants()).chain(extra) {
        let mut rng = Rng::new(seed);
        let (text, change) = mutate(&base, &mut rng);
        std::fs::write(dir.join("mutant.toml"), &text).unwrap();
        let command = commands[seed as usize % commands.len()];
        let mut args = command.to_vec();
        args.splice(
            1..1,
            ["mutant.toml", "-o", "out.h5", "--force", "--no-figure"],
        );
        let end = run(&args, &dir);
        tally.record(format!("seed {seed} {} ({change})", command[0]), end);
    }
    tally.finish("config");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// ROSS-file mutants given to `import-ross`.
#[test]
fn ross_mutants_never_crash_import() {
    let dir = dir("ross");
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/ross/stepped-rotor.toml"),
    )
    .unwrap();
    let mut tally = Tally::default();
    for seed in 0..mutants() {
        let mut rng = Rng::new(seed ^ 0x5EED);
        let (text, change) = mutate(&base, &mut rng);
        std::fs::write(dir.join("rotor.toml"), &text).unwrap();
        let end = run(
            &[
                "import-ross",
                "rotor.toml",
                "-o",
                "imported.toml",
                "--force",
            ],
            &dir,
        );
        tally.record(format!("seed {seed} import-ross ({change})"), end);
    }
    tally.finish("ross");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Random bit flips of a small map given to `merge`: every one is refused (the seal).
#[test]
fn map_bit_flips_never_crash_merge() {
    let dir = dir("flips");
    common::small_map(&dir, "\"contacts[*].friction_coefficient\" = [0.3]");
    let sound = std::fs::read(dir.join("map.h5")).unwrap();
    let mut tally = Tally::default();
    for seed in 0..4 * mutants() {
        let mut rng = Rng::new(seed ^ 0xF11F);
        let mut damaged = sound.clone();
        let byte = rng.below(damaged.len());
        let bit = rng.below(8);
        damaged[byte] ^= 1 << bit;
        std::fs::write(dir.join("damaged.h5"), &damaged).unwrap();
        let what = format!("seed {seed} merge (byte {byte} bit {bit})");
        let end = run(
            &["merge", "damaged.h5", "-o", "merged.h5", "--no-figure"],
            &dir,
        );
        if let End::Code(0, _) = end {
            tally
                .failures
                .push(format!("{what}: a damaged map was merged"));
        }
        tally.record(what, end);
    }
    tally.finish("flips");
    std::fs::remove_dir_all(&dir).unwrap();
}
