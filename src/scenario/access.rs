//! Where the files a scenario names may lie. People run scenario files they did not write (a
//! pull request in CI), so a path is judged after resolving it (made absolute, `..` and
//! symlinks followed), never by its text: a file must lie inside an allowed root, and
//! anything else is refused before it is read.
//!
//! The roots: the project (the nearest ancestor of the scenario holding `Cargo.toml` or
//! `.git`, else the current directory), the scenario's own folder, each folder given with
//! `--allow-path DIR` or in `PLANTBENCH_ALLOW_PATH` (`:`-separated), and, for `package://`
//! meshes only, the folders of `PLANTBENCH_PACKAGE_PATH` and `ROS_PACKAGE_PATH`.

use std::path::{Component, Path, PathBuf};

/// The environment variable listing extra allowed folders, `:`-separated.
pub const ALLOW_PATH_ENV: &str = "PLANTBENCH_ALLOW_PATH";

/// The environment variables whose folders hold `package://` meshes.
pub const PACKAGE_PATH_ENVS: [&str; 2] = ["PLANTBENCH_PACKAGE_PATH", "ROS_PACKAGE_PATH"];

/// The allowed roots of one scenario (or robot file), resolved once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Access {
    /// Folders any named file may lie in, canonical.
    roots: Vec<PathBuf>,
    /// Folders only `package://` meshes may also lie in, canonical.
    package_roots: Vec<PathBuf>,
}

/// A resolved path outside every allowed root: the path and the rule, for the message.
#[derive(Clone, Debug, PartialEq)]
pub struct Outside {
    /// The path as resolved (absolute, symlinks followed).
    pub resolved: PathBuf,
    /// What is allowed and how to allow more.
    pub rule: String,
}

impl std::fmt::Display for Outside {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "resolves to {}, {}", self.resolved.display(), self.rule)
    }
}

impl Access {
    /// The roots of the file at `path` (a scenario or robot file) with `allowed` folders
    /// (`--allow-path`) and those of `PLANTBENCH_ALLOW_PATH` added.
    pub fn around(path: &Path, allowed: &[PathBuf]) -> Self {
        let env_paths = |name: &str| -> Vec<PathBuf> {
            std::env::var_os(name)
                .map(|v| std::env::split_paths(&v).collect::<Vec<_>>())
                .unwrap_or_default()
                .into_iter()
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        };
        let file = canonical(path);
        let folder = file.parent().map(Path::to_path_buf);
        let project = folder
            .as_deref()
            .and_then(|f| {
                f.ancestors()
                    .find(|a| a.join("Cargo.toml").is_file() || a.join(".git").exists())
            })
            .map(Path::to_path_buf)
            .or_else(|| std::env::current_dir().ok());
        let mut roots: Vec<PathBuf> = project.into_iter().chain(folder).collect();
        roots.extend(allowed.iter().cloned());
        roots.extend(env_paths(ALLOW_PATH_ENV));
        let package_roots = PACKAGE_PATH_ENVS
            .iter()
            .flat_map(|v| env_paths(v))
            .collect();
        Self::with_roots(roots, package_roots)
    }

    /// Exactly these roots (canonicalised), nothing from the environment.
    pub fn with_roots(roots: Vec<PathBuf>, package_roots: Vec<PathBuf>) -> Self {
        let clean = |v: Vec<PathBuf>| {
            let mut out: Vec<PathBuf> = Vec::new();
            for p in v.iter().map(|p| canonical(p)) {
                if !out.contains(&p) {
                    out.push(p);
                }
            }
            out
        };
        Self {
            roots: clean(roots),
            package_roots: clean(package_roots),
        }
    }

    /// `path` resolved, if it lies inside an allowed root. A path that does not exist is
    /// judged by its nearest existing ancestor (the reader then reports it missing).
    pub fn confine(&self, path: &Path) -> Result<PathBuf, Outside> {
        self.confine_in(path, &self.roots, false)
    }

    /// [`Access::confine`] for a mesh a URDF names as `package://`: the package folders
    /// are allowed too.
    pub fn confine_package(&self, path: &Path) -> Result<PathBuf, Outside> {
        let all: Vec<PathBuf> = self
            .roots
            .iter()
            .chain(&self.package_roots)
            .cloned()
            .collect();
        self.confine_in(path, &all, true)
    }

    fn confine_in(
        &self,
        path: &Path,
        roots: &[PathBuf],
        package: bool,
    ) -> Result<PathBuf, Outside> {
        let resolved = canonical(path);
        if roots.iter().any(|r| resolved.starts_with(r)) {
            return Ok(resolved);
        }
        let shown: Vec<String> = roots.iter().map(|r| r.display().to_string()).collect();
        let package_note = if package {
            ", PLANTBENCH_PACKAGE_PATH or ROS_PACKAGE_PATH"
        } else {
            ""
        };
        Err(Outside {
            resolved,
            rule: format!(
                "outside the folders files may be read from ({}): the project, the scenario's \
                 folder, --allow-path DIR, {ALLOW_PATH_ENV}{package_note}; move the file there or \
                 allow its folder",
                shown.join(", ")
            ),
        })
    }
}

/// `path` made absolute with symlinks and `..` followed as the OS follows them: component
/// by component, each existing prefix resolved (so `link/..` is the link target's parent),
/// a component that does not exist taken as written (and removed again by a later `..`).
fn canonical(path: &Path) -> PathBuf {
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().map_or_else(|_| path.to_path_buf(), |d| d.join(path))
    };
    let mut out = PathBuf::new();
    for part in absolute.components() {
        match part {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => {
                out.push(other);
                if let Ok(resolved) = out.canonicalize() {
                    out = resolved;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_outside_dotdot_and_symlinks() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().join("project");
        std::fs::create_dir_all(root.join("scenarios")).unwrap();
        std::fs::write(root.join("scenarios/a.toml"), "x").unwrap();
        let outside = dir.path().join("secret.txt");
        std::fs::write(&outside, "secret").unwrap();
        let access = Access::with_roots(vec![root.clone()], vec![]);
        assert!(access.confine(&root.join("scenarios/a.toml")).is_ok());
        assert!(access.confine(&root.join("scenarios/missing.toml")).is_ok());
        let err = access
            .confine(&root.join("scenarios/../../secret.txt"))
            .unwrap_err();
        assert_eq!(err.resolved, outside.canonicalize().unwrap());
        assert!(access.confine(&root.join("nope/../../secret.txt")).is_err());
        assert!(access
            .confine(&root.join("nope/../scenarios/a.toml"))
            .is_ok());
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&outside, root.join("link.txt")).unwrap();
            assert!(access.confine(&root.join("link.txt")).is_err());
        }
        let wider = Access::with_roots(vec![root, dir.path().to_path_buf()], vec![]);
        assert!(wider.confine(&outside).is_ok());
    }

    #[test]
    fn package_folders_admit_package_meshes_only() {
        let dir = tempfile::tempdir().unwrap();
        let (root, pkg) = (dir.path().join("p"), dir.path().join("pkgs"));
        std::fs::create_dir_all(&root).unwrap();
        std::fs::create_dir_all(pkg.join("ur/meshes")).unwrap();
        let mesh = pkg.join("ur/meshes/base.dae");
        std::fs::write(&mesh, "x").unwrap();
        let access = Access::with_roots(vec![root], vec![pkg]);
        assert!(access.confine(&mesh).is_err());
        assert!(access.confine_package(&mesh).is_ok());
    }
}
