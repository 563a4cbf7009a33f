//! The launchers `sweep plan` writes: a Slurm job array, a Kubernetes Indexed Job and the
//! GNU parallel line. Each runs `rutgrid sweep run DIR`; the engine supplies the index
//! (`SLURM_ARRAY_TASK_ID`, `JOB_COMPLETION_INDEX`, `--index {}`).

use std::path::Path;

use super::SweepFile;
use crate::error::Error;

/// The most points the launchers run at once (`--max-parallel`; as many as a sweep holds).
pub const MAX_PARALLEL: usize = super::file::MAX_POINTS;

/// Choices for the launchers.
#[derive(Clone, Debug)]
pub struct LauncherOptions {
    /// The rutgrid executable the launchers call (default: the one planning).
    pub exe: String,
    /// `--adapter` for every point (cluster nodes often have no Vulkan: `cpu`).
    pub adapter: String,
    /// At most this many points at once (Slurm `%K`, Kubernetes parallelism, parallel -j);
    /// default [`LauncherOptions::cores`].
    pub max_parallel: usize,
    /// Container image for Kubernetes (holding rutgrid at `exe`).
    pub image: String,
    /// PersistentVolumeClaim that holds the sweep folder, mounted at its path.
    pub pvc: String,
    /// Slurm `--time` per point.
    pub time: String,
    /// Slurm `--cpus-per-task`.
    pub cpus: u32,
    /// Replace a plan already in the folder (its points and results are deleted).
    pub force: bool,
}

impl Default for LauncherOptions {
    fn default() -> Self {
        LauncherOptions {
            exe: std::env::current_exe()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|_| "rutgrid".into()),
            adapter: "auto".into(),
            max_parallel: Self::cores(),
            image: "rutgrid:latest".into(),
            pvc: "rutgrid-sweeps".into(),
            time: "01:00:00".into(),
            cpus: 2,
            force: false,
        }
    }
}

/// Characters a path may hold to enter a generated script or a Slurm directive unquoted: no
/// whitespace, quotes, `$`, backticks, backslashes, `;&|<>()*?[]{}!#~` or control characters.
fn path_safe(c: char) -> bool {
    c.is_ascii_alphanumeric() || "/._-+,:=@%^".contains(c) || (!c.is_ascii() && !c.is_control())
}

/// Characters the sweep folder's path may hold: those of [`path_safe`] and the space (users
/// keep studies in such folders; the shell lines and the `#SBATCH` line quote it).
fn dir_safe(c: char) -> bool {
    path_safe(c) || c == ' '
}

/// The `#SBATCH --output` value for the logs of the sweep in `d` (absolute): each `%` doubled
/// (Slurm expands `%x` in it, `%%` is a literal `%`), in double quotes when it holds a space
/// (sbatch's directive reader takes them: checked on slurm-wlm 22.05). A path relative to
/// the job's working directory does not escape the `%`: slurmd joins it to that directory
/// first and expands the whole.
pub fn slurm_output(d: &str) -> String {
    let p = format!("{}/logs/slurm-%A_%a.out", d.replace('%', "%%"));
    if p.contains(' ') {
        format!("\"{p}\"")
    } else {
        p
    }
}

/// How to submit the job array of the sweep in `d`, as a shell line.
pub fn sbatch_line(d: &str) -> String {
    format!("sbatch {}", q(&format!("{d}/slurm.sbatch")))
}

impl LauncherOptions {
    /// The cores of this machine (1 if unknown): the default of `max_parallel`, so the
    /// GNU parallel line runs no more points at once than the machine planning has cores.
    pub fn cores() -> usize {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }

    /// Refuse, before anything is written, every value that would enter a launcher in a
    /// form a shell, Slurm or Kubernetes could read as more than one value: the sweep's
    /// `name`, the sweep folder `dir` (absolute), and each option, naming the culprit and
    /// what it may hold. Values that pass are also shell-quoted where they are used.
    pub fn check(&self, name: &str, dir: &Path, file: &Path) -> Result<(), Error> {
        let bad = |what: &str, v: &str, allowed: &str| {
            Error::Argument(format!(
                "{what} {v:?}: not allowed in the launchers; allowed {allowed}"
            ))
        };
        if name.is_empty()
            || name.len() > 64
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || " _.-".contains(c))
        {
            return Err(bad(
                &format!("{}: name", file.display()),
                name,
                "1 to 64 of A-Z a-z 0-9 space _ . -",
            ));
        }
        let d = dir.display().to_string();
        if !d.chars().all(dir_safe) {
            return Err(bad(
                crate::face::pick(
                    "sweep plan --out (as an absolute path)",
                    "out (as an absolute path)",
                ),
                &d,
                "a path of letters, digits, spaces and / . _ - + , : = @ % ^ (no quotes, $, ` or control characters)",
            ));
        }
        if self.exe.is_empty() || !self.exe.chars().all(path_safe) {
            return Err(bad(
                "sweep plan --exe",
                &self.exe,
                "a path of letters, digits and / . _ - + , : = @ % ^",
            ));
        }
        if !["auto", "gpu", "software", "cpu"].contains(&self.adapter.as_str()) {
            return Err(bad(
                "sweep plan --adapter",
                &self.adapter,
                "auto, gpu, software or cpu",
            ));
        }
        let slurm_time = !self.time.is_empty()
            && self.time.len() <= 16
            && self
                .time
                .chars()
                .all(|c| c.is_ascii_digit() || c == ':' || c == '-');
        if !slurm_time {
            return Err(bad(
                "sweep plan --time",
                &self.time,
                "a Slurm time limit: digits, ':' and '-' (e.g. 01:00:00 or 2-00:00:00)",
            ));
        }
        if self.cpus == 0 || self.cpus > 4096 {
            return Err(Error::Argument(format!(
                "sweep plan --cpus {}: allowed 1 to 4096",
                self.cpus
            )));
        }
        if self.max_parallel == 0 || self.max_parallel > MAX_PARALLEL {
            let k = self.max_parallel;
            return Err(Error::Argument(format!(
                "{}: allowed 1 to {MAX_PARALLEL}",
                crate::face::pick(
                    format!("sweep plan --max-parallel {k}"),
                    format!("max_parallel={k}")
                )
            )));
        }
        let dns = |v: &str| {
            !v.is_empty()
                && v.len() <= 253
                && v.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '.')
        };
        if !dns(&self.pvc) {
            return Err(bad(
                "sweep plan --pvc",
                &self.pvc,
                "a Kubernetes name: a-z 0-9 - . (at most 253)",
            ));
        }
        if self.image.is_empty()
            || !self
                .image
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "/._-:@".contains(c))
        {
            return Err(bad(
                "sweep plan --image",
                &self.image,
                "an image reference: A-Z a-z 0-9 / . _ - : @",
            ));
        }
        Ok(())
    }
}

/// `s` as one shell word: bare when it holds only characters no shell reads specially, else
/// single-quoted.
pub fn q(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-:=+,".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The sweep's name in the launchers: the file's `name`, else the folder's name with every
/// character outside A-Z a-z 0-9 _ . - made a `-` (a folder name is not refused for it).
pub fn job_name(sweep: &SweepFile, dir: &Path) -> String {
    sweep.name.clone().unwrap_or_else(|| {
        let n: String = dir
            .file_name()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned())
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "_.-".contains(c) {
                    c
                } else {
                    '-'
                }
            })
            .take(64)
            .collect();
        if n.trim_matches('-').is_empty() {
            "sweep".into()
        } else {
            n
        }
    })
}

/// Write `slurm.sbatch`, `k8s-job.yaml` and `parallel.sh` for `n` points in `dir`
/// (absolute); returns the GNU parallel line.
pub fn write(
    dir: &Path,
    sweep: &SweepFile,
    n: usize,
    o: &LauncherOptions,
) -> Result<String, Error> {
    let d = dir.display().to_string();
    let name = job_name(sweep, dir);
    let job: String = name
        .to_lowercase()
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect::<String>()
        .trim_matches('-')
        .chars()
        .take(40)
        .collect();
    let job = if job.is_empty() { "sweep".into() } else { job };
    let k = o.max_parallel.max(1);
    let last = n.saturating_sub(1);
    let exe = q(&o.exe);
    let slurm = format!(
        r#"#!/bin/bash
# rutgrid sweep "{name}": {n} points, one array task each (the task id is the point index).
# Submit: {submit}   Progress: rutgrid sweep status {dq}
# Finished points are skipped, so resubmitting the same array reruns only the others.
#SBATCH --job-name=rutgrid-{job}
#SBATCH --array=0-{last}%{k}
#SBATCH --cpus-per-task={cpus}
#SBATCH --time={time}
#SBATCH --output={output}
set -euo pipefail
RUTGRID=${{RUTGRID:-{exe}}}
exec "$RUTGRID" sweep run {dq} --adapter {adapter}
"#,
        cpus = o.cpus,
        time = o.time,
        submit = sbatch_line(&d),
        output = slurm_output(&d),
        dq = q(&d),
        adapter = q(&o.adapter),
    );
    crate::output::write_atomic(&dir.join("slurm.sbatch"), slurm.as_bytes())?;
    let k8s = format!(
        r#"# rutgrid sweep "{name}": {n} points as a Kubernetes Indexed Job (JOB_COMPLETION_INDEX is
# the point index). The sweep folder lives on the PersistentVolumeClaim {pvc:?}, mounted at
# the same path it had when planned; the image holds rutgrid at {exe_json}.
#   kubectl apply -f {yaml}
apiVersion: batch/v1
kind: Job
metadata:
  name: rutgrid-{job}
spec:
  completionMode: Indexed
  completions: {n}
  parallelism: {k}
  backoffLimitPerIndex: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: point
          image: {image_json}
          command: [{exe_json}, "sweep", "run", {d_json}, "--adapter", {adapter_json}]
          resources:
            requests:
              cpu: "{cpus}"
          volumeMounts:
            - name: sweep
              mountPath: {d_json}
      volumes:
        - name: sweep
          persistentVolumeClaim:
            claimName: {pvc_json}
"#,
        pvc = o.pvc,
        cpus = o.cpus,
        yaml = q(&format!("{d}/k8s-job.yaml")),
        exe_json = serde_json::to_string(&o.exe).unwrap_or_default(),
        image_json = serde_json::to_string(&o.image).unwrap_or_default(),
        d_json = serde_json::to_string(&d).unwrap_or_default(),
        adapter_json = serde_json::to_string(&o.adapter).unwrap_or_default(),
        pvc_json = serde_json::to_string(&o.pvc).unwrap_or_default(),
    );
    crate::output::write_atomic(&dir.join("k8s-job.yaml"), k8s.as_bytes())?;
    let line = format!(
        "parallel --quote -j {k} --joblog {} {exe} sweep run {} --adapter {} --index {{}} ::: $(seq 0 {last})",
        q(&format!("{d}/logs/parallel.log")),
        q(&d),
        q(&o.adapter)
    );
    // The script calls "$RUTGRID" (overridable: RUTGRID=/path/to/rutgrid ./parallel.sh);
    // --quote keeps parallel from handing the arguments to a shell a second time.
    let sh = format!(
        "#!/bin/sh\n# rutgrid sweep \"{name}\": {n} points with GNU parallel, {k} at a time.\n# The binary: RUTGRID=/path/to/rutgrid {}\nRUTGRID=${{RUTGRID:-{exe}}}\nexec parallel --quote -j {k} --joblog {} \"$RUTGRID\" sweep run {} --adapter {} --index {{}} ::: $(seq 0 {last})\n",
        q(&format!("{d}/parallel.sh")),
        q(&format!("{d}/logs/parallel.log")),
        q(&d),
        q(&o.adapter)
    );
    crate::output::write_atomic(&dir.join("parallel.sh"), sh.as_bytes())?;
    #[cfg(unix)]
    for f in ["slurm.sbatch", "parallel.sh"] {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(dir.join(f), std::fs::Permissions::from_mode(0o755));
    }
    Ok(line)
}
