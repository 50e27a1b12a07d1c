//! Coverage-guided fuzzing with AFL++ on the stable toolchain (afl.rs), over the same targets
//! and contract as tests/fuzz.rs (`tests/fuzz_targets`). Built and run by
//! `launch_scripts/fuzz_afl.sh`:
//!
//!     afl_fuzz TARGET                 read inputs from AFL++ (persistent mode)
//!     afl_fuzz --seeds TARGET DIR     write the target's seeds into DIR, for `afl-fuzz -i`
//!     afl_fuzz --list                 the targets' names

#[path = "../tests/fuzz_targets/mod.rs"]
mod fuzz_targets;

use fuzz_targets::{TARGETS, Target};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let target = |name: &str| {
        Target::from_name(name).unwrap_or_else(|| {
            let names: Vec<&str> = TARGETS.iter().map(|t| t.name()).collect();
            eprintln!("afl_fuzz: unknown target `{name}`; the targets: {}", names.join(", "));
            std::process::exit(2)
        })
    };
    match args.as_slice() {
        [list] if list == "--list" => TARGETS.iter().for_each(|t| println!("{}", t.name())),
        [flag, name, dir] if flag == "--seeds" => {
            std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("creating {dir}: {e}"));
            for (i, seed) in target(name).seeds().iter().enumerate() {
                let path = std::path::Path::new(dir).join(format!("seed_{i}"));
                std::fs::write(&path, seed).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
            }
        }
        [name] => {
            let target = target(name);
            // built once, outside the loop: the seeds' statics (a generated house, the model)
            let _ = target.seeds();
            afl::fuzz!(|data: &[u8]| {
                if let Err(broken) = target.check(data) {
                    panic!("{}: {broken}", target.name());
                }
            });
        }
        _ => {
            eprintln!("usage: afl_fuzz TARGET | afl_fuzz --seeds TARGET DIR | afl_fuzz --list");
            std::process::exit(2);
        }
    }
}
