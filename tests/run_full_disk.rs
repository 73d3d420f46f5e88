//! A full disk (issue 13): a run into a small tmpfs fails with exit 1, naming the file and the
//! OS error; it leaves no half-written file under a final name (every Parquet file there reads
//! back whole) and no temporary file; once room is made, `--resume` gives the bytes of an
//! uninterrupted run. Needs root (to mount the tmpfs); elsewhere it says so and passes.

mod run_support;
use run_support::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A mounted tmpfs, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(at).unwrap();
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", at.to_str().unwrap()])
            .stderr(std::process::Stdio::null())
            .status()
            .ok()?;
        status.success().then(|| Tmpfs(at.to_path_buf()))
    }

    fn resize(&self, size: &str) {
        let status = Command::new("mount")
            .args(["-o", &format!("remount,size={size}"), self.0.to_str().unwrap()])
            .status()
            .unwrap();
        assert!(status.success(), "cannot resize the tmpfs");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).into_iter().flatten() {
        let p = e.unwrap().path();
        if p.is_dir() { walk(&p, out) } else { out.push(p) }
    }
}

#[test]
fn a_full_disk_fails_cleanly_and_resume_after_room_is_made_gives_the_uninterrupted_tables() {
    let dir = scratch("full-disk");
    let Some(disk) = Tmpfs::mount(&dir.join("disk"), "160k") else {
        println!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    };
    let reference = dir.join("reference");
    let job = job("resume.toml");
    ok(&gearbif(&["run", &job, "--out", reference.to_str().unwrap(), "--quiet", "--no-plots"]));

    // resume.toml writes about 300 kB of chunk files: 160 kB is full well before the end.
    let out = disk.0.join("out");
    let r = gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--quiet", "--no-plots"]);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "stderr: {err}");
    assert!(err.contains("No space left on device") && err.contains(out.to_str().unwrap()), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.matches("No space left on device").count(), 1, "the OS error, once: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");

    let mut files = Vec::new();
    walk(&out, &mut files);
    assert!(
        files.iter().any(|p| p.to_string_lossy().contains("chunks/tasks-")),
        "no chunk finished: {files:?}"
    );
    for p in &files {
        let name = p.to_string_lossy();
        assert!(!name.ends_with(".partial"), "a temporary file is left: {name}");
        if name.ends_with(".parquet") {
            let rows: usize = read(p).0.iter().map(|b| b.num_rows()).sum();
            assert!(rows > 0, "{name} is empty");
        } else if name.ends_with(".json") {
            let text = std::fs::read_to_string(p).unwrap();
            assert!(serde_json::from_str::<serde_json::Value>(&text).is_ok(), "{name} is cut off");
        }
    }
    assert_eq!(manifest(&out)["state"], "running");

    disk.resize("64m");
    ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume", "--quiet", "--no-plots"]));
    assert_eq!(tables_bytes(&out), tables_bytes(&reference), "the resumed tables differ from a single run's");
    drop(disk);
    let _ = std::fs::remove_dir_all(&dir);
}
