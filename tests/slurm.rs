//! A real single-node Slurm cluster (Debian's slurm-wlm and munge, brought up
//! by `contrib/slurm/local-cluster.sh` in a temporary folder) renders Ember's
//! Cornell box as a 4-task array job plus a dependent merge job
//! (`contrib/slurm/submit.sh`); the merged image must be bit-identical to a
//! single-process render. Skips with a message where Slurm is absent or the
//! test does not run as root (`SlurmUser=root`); under `CI=true` it must run.

use std::path::{Path, PathBuf};
use std::process::Command;

const EMBER: &str = env!("CARGO_BIN_EXE_ember");

fn have(tool: &str) -> bool {
    ["/usr/sbin", "/usr/bin", "/sbin", "/bin"]
        .iter()
        .any(|d| Path::new(d).join(tool).is_file())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[test]
fn four_shard_array_job_merges_to_the_bits_of_one_render() {
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let missing: Vec<&str> = ["munged", "slurmctld", "slurmd", "sbatch"]
        .into_iter()
        .filter(|t| !have(t))
        .collect();
    if !missing.is_empty() || !is_root() {
        let why = if missing.is_empty() {
            "the test is not running as root (the cluster uses SlurmUser=root)".to_string()
        } else {
            format!(
                "{} not installed (apt-get install slurm-wlm munge)",
                missing.join(", ")
            )
        };
        assert!(!ci, "CI=true but the Slurm test cannot run: {why}");
        eprintln!("skipping the Slurm test: {why}");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = root.join("scenes/cornell_box.xml");
    let out: PathBuf =
        std::env::temp_dir().join(format!("ember-slurm-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let render_opts = ["--scale", "0.1", "--threads", "1"];
    let status = Command::new("timeout")
        .arg("240")
        .arg(root.join("contrib/slurm/local-cluster.sh"))
        .arg(root.join("contrib/slurm/submit.sh"))
        .arg("--wait")
        .arg(&scene)
        .arg(&out)
        .args(["cornell_box.exr", "16", "4"])
        .args(render_opts)
        .env("EMBER", EMBER)
        .env("CLUSTER_TIMEOUT", "180")
        .status()
        .unwrap();
    assert!(status.success(), "the Slurm job failed: {status}");
    for k in 0..4 {
        assert!(
            out.join(format!("part-{k}/cornell_box.exr.ember"))
                .is_file(),
            "shard {k}"
        );
    }
    let single = out.join("single");
    let o = Command::new(EMBER)
        .arg("render")
        .arg(&scene)
        .args(["--spp", "16", "--keep-state"])
        .args(render_opts)
        .arg("--out")
        .arg(&single)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in [
        "cornell_box.exr",
        "cornell_box.exr.ember",
        "cornell_box.png",
    ] {
        let merged = std::fs::read(out.join(name)).unwrap();
        assert!(
            merged == std::fs::read(single.join(name)).unwrap(),
            "{name} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
