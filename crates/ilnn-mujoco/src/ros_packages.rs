//! Resolving the mesh URIs of a URDF the way ROS tools do: `package://<name>/<path>`, `file://<path>` and
//! plain paths (relative to the URDF's folder).
//!
//! A package `<name>` is looked for, in this order:
//! 1. the experiment's `[plant] packages = { name = "folder" }`;
//! 2. each `ROS_PACKAGE_PATH` entry: a folder named `<name>` below it, or holding a `package.xml` whose
//!    `<name>` is `<name>` (searched two levels deep), then each `AMENT_PREFIX_PATH` entry's
//!    `share/<name>`;
//! 3. the URDF's own ancestors: the nearest one named `<name>` or holding a `package.xml` naming it, and a
//!    folder `<name>` beside any ancestor (how description packages come out of wheels and archives).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::MujocoError;

/// Where `package://` URIs are looked for.
#[derive(Debug, Clone, Default)]
pub struct PackageSearch {
    /// Packages named explicitly: name → folder.
    pub explicit: BTreeMap<String, PathBuf>,
    /// `ROS_PACKAGE_PATH` entries.
    pub ros_package_path: Vec<PathBuf>,
    /// `AMENT_PREFIX_PATH` entries.
    pub ament_prefix_path: Vec<PathBuf>,
    /// The URDF's folder (relative paths and the ancestor search start here).
    pub urdf_dir: PathBuf,
}

/// How deep below a `ROS_PACKAGE_PATH` entry a `package.xml` is looked for.
const SEARCH_DEPTH: usize = 2;

impl PackageSearch {
    /// The search for a URDF in `urdf_dir`, with the `explicit` packages and the environment's
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`.
    pub fn new(urdf_dir: &Path, explicit: &BTreeMap<String, PathBuf>) -> Self {
        let split = |var: &str| -> Vec<PathBuf> {
            std::env::var_os(var)
                .map(|v| std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()).collect())
                .unwrap_or_default()
        };
        Self {
            explicit: explicit.clone(),
            ros_package_path: split("ROS_PACKAGE_PATH"),
            ament_prefix_path: split("AMENT_PREFIX_PATH"),
            urdf_dir: urdf_dir.to_path_buf(),
        }
    }

    /// The file a mesh URI of link `link` names, or an error naming the URI, the link and every place
    /// searched.
    pub fn resolve(&self, uri: &str, link: &str) -> Result<PathBuf, MujocoError> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (name, path) = rest.split_once('/').unwrap_or((rest, ""));
            let mut searched = Vec::new();
            let found = self.find_package(name, &mut searched);
            return match found {
                Some(root) => Ok(root.join(path)),
                None => Err(MujocoError::PackageNotFound {
                    uri: uri.to_string(),
                    link: link.to_string(),
                    package: name.to_string(),
                    searched: searched.join(", "),
                }),
            };
        }
        let path = uri.strip_prefix("file://").unwrap_or(uri);
        let path = Path::new(path);
        Ok(if path.is_absolute() { path.to_path_buf() } else { self.urdf_dir.join(path) })
    }

    /// The folder of package `name`, noting every place looked at in `searched`.
    fn find_package(&self, name: &str, searched: &mut Vec<String>) -> Option<PathBuf> {
        if let Some(dir) = self.explicit.get(name) {
            // A package named explicitly is looked for there alone: a folder that does not exist is a typo,
            // not a cue to load another copy of the package from elsewhere.
            if dir.is_dir() {
                return Some(dir.clone());
            }
            searched.push(format!("[plant] packages.{name} = {} (no such folder)", dir.display()));
            return None;
        } else {
            searched.push("[plant] packages (not given)".into());
        }
        for entry in &self.ros_package_path {
            searched.push(format!("ROS_PACKAGE_PATH entry {}", entry.display()));
            if let Some(dir) = find_below(entry, name, SEARCH_DEPTH) {
                return Some(dir);
            }
        }
        if self.ros_package_path.is_empty() {
            searched.push("ROS_PACKAGE_PATH (not set)".into());
        }
        for prefix in &self.ament_prefix_path {
            let dir = prefix.join("share").join(name);
            searched.push(dir.display().to_string());
            if dir.is_dir() {
                return Some(dir);
            }
        }
        if self.ament_prefix_path.is_empty() {
            searched.push("AMENT_PREFIX_PATH (not set)".into());
        }
        let start = std::fs::canonicalize(&self.urdf_dir).unwrap_or_else(|_| self.urdf_dir.clone());
        searched.push(format!("the ancestors of {} and the folders beside them", start.display()));
        for dir in start.ancestors() {
            if is_package(dir, name) {
                return Some(dir.to_path_buf());
            }
            let beside = dir.join(name);
            if beside.is_dir() {
                return Some(beside);
            }
        }
        None
    }
}

/// Whether `dir` is package `name`: named so, or holding a `package.xml` whose `<name>` is `name`.
fn is_package(dir: &Path, name: &str) -> bool {
    dir.file_name().is_some_and(|n| n == name) || package_xml_name(dir).is_some_and(|n| n == name)
}

/// The `<name>` of `dir/package.xml`, if there is one.
fn package_xml_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = text[start..].find("</name>")? + start;
    Some(text[start..end].trim().to_string())
}

/// A folder that is package `name` at most `depth` levels below `root` (breadth first, sorted, so the
/// answer does not depend on the order the file system lists folders in).
fn find_below(root: &Path, name: &str, depth: usize) -> Option<PathBuf> {
    let mut level = vec![root.to_path_buf()];
    for _ in 0..=depth {
        let mut next = Vec::new();
        for dir in &level {
            if is_package(dir, name) {
                return Some(dir.clone());
            }
            if let Ok(entries) = std::fs::read_dir(dir) {
                let mut subs: Vec<PathBuf> = entries.flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect();
                subs.sort();
                next.extend(subs);
            }
        }
        level = next;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> tempfile::TempDir {
        let t = tempfile::tempdir().unwrap();
        for d in
            ["ws/src/arm_description/urdf", "ws/src/other/meshes", "prefix/share/amented/meshes", "wheel/share/beside"]
        {
            std::fs::create_dir_all(t.path().join(d)).unwrap();
        }
        std::fs::write(t.path().join("ws/src/other/package.xml"), "<package><name>renamed</name></package>").unwrap();
        t
    }

    #[test]
    fn packages_resolve_in_the_documented_order_and_a_miss_names_every_place() {
        let t = tree();
        let urdf_dir = t.path().join("ws/src/arm_description/urdf");
        let mut s = PackageSearch { urdf_dir: urdf_dir.clone(), ..Default::default() };
        // The URDF's own package, by its folder's name.
        let p = s.resolve("package://arm_description/meshes/a.dae", "base").unwrap();
        assert_eq!(p, urdf_dir.canonicalize().unwrap().parent().unwrap().join("meshes/a.dae"));
        // file:// and relative paths.
        assert_eq!(s.resolve("file:///abs/b.stl", "l").unwrap(), PathBuf::from("/abs/b.stl"));
        assert_eq!(s.resolve("../meshes/c.obj", "l").unwrap(), urdf_dir.join("../meshes/c.obj"));
        // A package.xml's <name> on ROS_PACKAGE_PATH, two levels down; AMENT_PREFIX_PATH's share/<name>.
        s.ros_package_path = vec![t.path().join("ws")];
        s.ament_prefix_path = vec![t.path().join("prefix")];
        assert_eq!(s.resolve("package://renamed/m.stl", "l").unwrap(), t.path().join("ws/src/other/m.stl"));
        assert_eq!(s.resolve("package://amented/m.stl", "l").unwrap(), t.path().join("prefix/share/amented/m.stl"));
        // The explicit table wins.
        s.explicit.insert("amented".into(), t.path().join("wheel"));
        assert_eq!(s.resolve("package://amented/m.stl", "l").unwrap(), t.path().join("wheel/m.stl"));
        // A package named explicitly at a folder that does not exist is a miss, even where the URDF's own
        // folders hold a package of that name.
        s.explicit.insert("arm_description".into(), t.path().join("no/such/dir"));
        let e = s.resolve("package://arm_description/meshes/a.dae", "base").unwrap_err().to_string();
        assert!(e.contains("packages.arm_description") && e.contains("(no such folder)"), "{e}");
        s.explicit.remove("arm_description");
        // A miss: one error naming the URI, the link and each place.
        let e = s.resolve("package://nowhere/x.dae", "forearm").unwrap_err().to_string();
        for needle in ["package://nowhere/x.dae", "`forearm`", "ROS_PACKAGE_PATH entry", "share/nowhere", "ancestors"] {
            assert!(e.contains(needle), "`{needle}` missing: {e}");
        }
    }

    #[test]
    fn a_package_beside_an_ancestor_is_found() {
        let t = tree();
        std::fs::create_dir_all(t.path().join("wheel/share/beside/robots/x/urdf")).unwrap();
        let s = PackageSearch { urdf_dir: t.path().join("wheel/share/beside/robots/x/urdf"), ..Default::default() };
        let p = s.resolve("package://beside/robots/x/meshes/m.stl", "l").unwrap();
        assert_eq!(p, t.path().join("wheel/share/beside").canonicalize().unwrap().join("robots/x/meshes/m.stl"));
    }
}
