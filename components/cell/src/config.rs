//! The cell file (`models/cell.toml`): arm placement, table, fixtures, pieces,
//! pick area, slots, place areas, homes, margins, scalings. See the file itself for the
//! meaning of each key; every key carries its unit.

use crate::arm_model::{ArmModel, JointVector, DOF};
use crate::error::{CellError, Result};
use crate::frame::Frame;
use crate::toml_reader::{describe, Fields};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// An axis-aligned-in-yaw box: the table or a fixture.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxObstacle {
    /// Name (`table` or the fixture's name).
    pub name: String,
    /// Pose of the box centre in the world (rotation about z only).
    pub pose: Frame,
    /// Half extents, m.
    pub half: Vector3<f64>,
}

/// One arm's placement, as written in the cell file.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPlacement {
    /// `left` or `right` (any unique name).
    pub name: String,
    /// Base frame in the world.
    pub base: Frame,
    /// Home configuration, rad.
    pub home: JointVector,
}

/// A place slot: where the piece with this id goes.
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    /// Piece id (`red`, `green`, …).
    pub id: String,
    /// Slot centre x, m (world).
    pub x: f64,
    /// Slot centre y, m.
    pub y: f64,
    /// Piece yaw in the slot, rad.
    pub yaw: f64,
}

/// Rectangle of pick poses (piece centres) and their minimum spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PickArea {
    /// Bounds, m.
    pub x_min: f64,
    /// Upper x bound, m.
    pub x_max: f64,
    /// Lower y bound, m.
    pub y_min: f64,
    /// Upper y bound, m.
    pub y_max: f64,
    /// Minimum distance between piece centres, m.
    pub min_separation: f64,
}

impl PickArea {
    /// Whether a point lies in the rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_min..=self.x_max).contains(&x) && (self.y_min..=self.y_max).contains(&y)
    }
}

/// A rectangle of place poses (piece centres) for random pieces beyond the
/// slots (`[[place_areas]]`): piece 5 on of a random task goes somewhere in one.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaceArea {
    /// Name, for errors and docs (`far`, `near`).
    pub name: String,
    /// Lower x bound, m.
    pub x_min: f64,
    /// Upper x bound, m.
    pub x_max: f64,
    /// Lower y bound, m.
    pub y_min: f64,
    /// Upper y bound, m.
    pub y_max: f64,
    /// Minimum distance of a place drawn here from every other place (slots
    /// and drawn places), m.
    pub min_separation: f64,
}

impl PlaceArea {
    /// Whether a point lies in the rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_min..=self.x_max).contains(&x) && (self.y_min..=self.y_max).contains(&y)
    }

    /// Its area, m².
    pub fn area(&self) -> f64 {
        (self.x_max - self.x_min) * (self.y_max - self.y_min)
    }
}

/// Everything in the cell file, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct CellConfig {
    /// The file it came from.
    pub source: PathBuf,
    /// URDF path, resolved against the cell file's directory.
    pub urdf: PathBuf,
    /// The table; its top is the plane z = `table.pose.p.z + table.half.z`.
    pub table: BoxObstacle,
    /// Other static boxes.
    pub fixtures: Vec<BoxObstacle>,
    /// The arms, in file order.
    pub arms: Vec<ArmPlacement>,
    /// Piece box size, m.
    pub piece_size: Vector3<f64>,
    /// Where pieces are picked.
    pub pick_area: PickArea,
    /// Where pieces are placed: the first random pieces, one per slot.
    pub slots: Vec<Slot>,
    /// Where random pieces beyond the slots are placed (may be empty).
    pub place_areas: Vec<PlaceArea>,
    /// Pre-grasp height above the grasp pose, m.
    pub approach_height: f64,
    /// Arm–arm clearance, m.
    pub margin: f64,
    /// Arm–environment clearance, m.
    pub environment_margin: f64,
    /// Fraction of velocity limits used for planning.
    pub velocity_scaling: f64,
    /// Fraction of acceleration limits used for planning.
    pub acceleration_scaling: f64,
    /// Distance planned joint positions keep from both ends of the URDF's
    /// ranges, rad (the bridges refuse trajectories closer than their own
    /// margin, 1° by default: drake-iiwa-driver clamps commands 1° inside).
    pub joint_limit_margin_rad: f64,
    /// Time the arm stands still at a pick while the gripper closes, s (the
    /// motion planners end a to-pick with it; the GMP closes the gripper inside it).
    pub grasp_dwell_s: f64,
    /// Time the arm stands still at a place while the gripper opens, s.
    pub release_dwell_s: f64,
}

const XYZ_M: &str = "3 numbers [x, y, z] in metres";

impl CellConfig {
    /// Reads the cell file. Home joints are checked against `model` when given.
    pub fn load(path: &Path) -> Result<CellConfig> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses cell-file text; `path` names the file in errors and anchors the URDF path.
    pub fn parse(text: &str, path: &Path) -> Result<CellConfig> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| CellError::Syntax {
                file: path.to_path_buf(),
                format: "TOML",
                message: e.message().to_string(),
            })?;
        let root = Fields::root(path, &table);
        let dir = path.parent().unwrap_or(Path::new("."));

        let model = root.table("model", "a [model] table with `urdf`")?;
        let urdf =
            dir.join(model.string("urdf", "path of the arm URDF, relative to the cell file")?);
        model.finish()?;

        let t = root.table("table", "a [table] with center_xyz_m and size_xyz_m")?;
        let table_box = read_box(&t, "table".into())?;
        t.finish()?;

        let mut fixtures = Vec::new();
        for f in root.tables_or_empty("fixtures", "[[fixtures]] tables")? {
            let name = f.string("name", "a fixture name")?;
            fixtures.push(read_box(&f, name)?);
            f.finish()?;
        }

        let mut arms = Vec::new();
        for a in root.tables("arms", "[[arms]] tables, one per arm")? {
            let name = a.string("name", "an arm name such as `left`")?;
            let xyz = a.array::<3>("base_xyz_m", XYZ_M)?;
            let yaw = a
                .f64("base_yaw_deg", "base rotation about z, degrees")?
                .to_radians();
            let home_t = a.table("home_deg", "a table joint1 … joint7 of angles in degrees")?;
            let home = read_joint_map(&home_t)?;
            a.finish()?;
            arms.push(ArmPlacement {
                name,
                base: Frame::from_xyz_rpy(xyz, [0.0, 0.0, yaw]),
                home,
            });
        }
        if arms.is_empty() {
            return Err(root.invalid("arms", "at least one [[arms]] table", "none"));
        }
        for (i, a) in arms.iter().enumerate() {
            if arms[..i].iter().any(|b| b.name == a.name) {
                return Err(root.invalid(
                    "arms",
                    "unique arm names",
                    format!("`{}` twice", a.name),
                ));
            }
        }

        let p = root.table("pieces", "a [pieces] table with size_xyz_m")?;
        let size = p.array::<3>("size_xyz_m", XYZ_M)?;
        if size.iter().any(|s| *s <= 0.0) {
            return Err(p.invalid("size_xyz_m", "positive sizes", format!("{size:?}")));
        }
        p.finish()?;

        let pa = root.table("pick_area", "a [pick_area] table")?;
        let pick_area = PickArea {
            x_min: pa.f64("x_min_m", "metres")?,
            x_max: pa.f64("x_max_m", "metres")?,
            y_min: pa.f64("y_min_m", "metres")?,
            y_max: pa.f64("y_max_m", "metres")?,
            min_separation: pa.f64_in("min_separation_m", 0.0, 10.0, "metres, >= 0")?,
        };
        if pick_area.x_min >= pick_area.x_max || pick_area.y_min >= pick_area.y_max {
            return Err(pa.invalid(
                "x_min_m",
                "x_min_m < x_max_m and y_min_m < y_max_m",
                "an empty rectangle",
            ));
        }
        pa.finish()?;

        let mut slots: Vec<Slot> = Vec::new();
        for s in root.tables("slots", "[[slots]] tables, one per piece id")? {
            let slot = Slot {
                id: s.string("id", "the piece id placed here")?,
                x: s.f64("x_m", "metres")?,
                y: s.f64("y_m", "metres")?,
                yaw: s.f64_or("yaw_deg", 0.0, "degrees")?.to_radians(),
            };
            if slots.iter().any(|o| o.id == slot.id) {
                return Err(s.invalid("id", "a unique piece id", format!("`{}` twice", slot.id)));
            }
            s.finish()?;
            slots.push(slot);
        }

        let mut place_areas: Vec<PlaceArea> = Vec::new();
        for a in root.tables_or_empty(
            "place_areas",
            "[[place_areas]] tables: name, x_min_m, x_max_m, y_min_m, y_max_m, min_separation_m",
        )? {
            let area = PlaceArea {
                name: a.string("name", "an area name such as `far`")?,
                x_min: a.f64("x_min_m", "metres")?,
                x_max: a.f64("x_max_m", "metres")?,
                y_min: a.f64("y_min_m", "metres")?,
                y_max: a.f64("y_max_m", "metres")?,
                min_separation: a.f64_in("min_separation_m", 0.0, 10.0, "metres, >= 0")?,
            };
            if !(area.x_min < area.x_max && area.y_min < area.y_max) {
                return Err(a.invalid(
                    "x_min_m",
                    "x_min_m < x_max_m and y_min_m < y_max_m",
                    "an empty rectangle",
                ));
            }
            if place_areas.iter().any(|o| o.name == area.name) {
                return Err(a.invalid(
                    "name",
                    "a unique area name",
                    format!("`{}` twice", area.name),
                ));
            }
            a.finish()?;
            place_areas.push(area);
        }

        let g = root.table("grasp", "a [grasp] table with approach_height_m")?;
        let approach_height = g.f64_in("approach_height_m", 0.0, 1.0, "metres in [0, 1]")?;
        g.finish()?;
        let s = root.table("safety", "a [safety] table with margin_m")?;
        let margin = s.f64_in("margin_m", 0.0, 1.0, "metres in [0, 1]")?;
        let environment_margin = s.f64_in("environment_margin_m", 0.0, 1.0, "metres in [0, 1]")?;
        s.finish()?;
        let m = root.table("motion", "a [motion] table with velocity_scaling")?;
        let velocity_scaling = m.f64_in("velocity_scaling", 1e-3, 1.0, "a fraction in (0, 1]")?;
        let acceleration_scaling =
            m.f64_in("acceleration_scaling", 1e-3, 1.0, "a fraction in (0, 1]")?;
        let joint_limit_margin_deg =
            m.f64_in("joint_limit_margin_deg", 0.0, 10.0, "degrees in [0, 10]")?;
        let grasp_dwell_s = m.f64_in("grasp_dwell_s", 0.0, 10.0, "seconds in [0, 10]")?;
        let release_dwell_s = m.f64_in("release_dwell_s", 0.0, 10.0, "seconds in [0, 10]")?;
        m.finish()?;
        root.finish()?;

        Ok(CellConfig {
            source: path.to_path_buf(),
            urdf,
            table: table_box,
            fixtures,
            arms,
            piece_size: Vector3::from(size),
            pick_area,
            slots,
            place_areas,
            approach_height,
            margin,
            environment_margin,
            velocity_scaling,
            acceleration_scaling,
            joint_limit_margin_rad: joint_limit_margin_deg.to_radians(),
            grasp_dwell_s,
            release_dwell_s,
        })
    }

    /// Checks the homes against the model's limits (the file is read before the URDF).
    pub fn check_against(&self, model: &ArmModel) -> Result<()> {
        for a in &self.arms {
            model
                .check_limits(&a.home)
                .map_err(|e| CellError::InvalidField {
                    file: self.source.clone(),
                    field: format!("arms.{}.home_deg", a.name),
                    expected: "angles within the URDF limits".into(),
                    found: e.to_string(),
                })?;
        }
        Ok(())
    }

    /// Height of the table top, m.
    pub fn table_top(&self) -> f64 {
        self.table.pose.p.z + self.table.half.z
    }
}

fn read_box(f: &Fields, name: String) -> Result<BoxObstacle> {
    let c = f.array::<3>("center_xyz_m", XYZ_M)?;
    let s = f.array::<3>("size_xyz_m", XYZ_M)?;
    if s.iter().any(|v| *v <= 0.0) {
        return Err(f.invalid("size_xyz_m", "positive sizes", format!("{s:?}")));
    }
    let yaw = f.f64_or("yaw_deg", 0.0, "degrees")?.to_radians();
    Ok(BoxObstacle {
        name,
        pose: Frame::from_xyz_rpy(c, [0.0, 0.0, yaw]),
        half: Vector3::from(s) * 0.5,
    })
}

/// Reads `{ joint1 = …, …, joint7 = … }` in degrees; unknown names are errors.
fn read_joint_map(f: &Fields) -> Result<JointVector> {
    let names = crate::arm_model::JOINT_NAMES;
    let mut q = [f64::NAN; DOF];
    for (k, v) in f.entries() {
        let Some(i) = names.iter().position(|n| n == k) else {
            return Err(CellError::UnknownJoint {
                file: f.file(),
                field: f.path().to_string(),
                joint: k.clone(),
                expected: names.join(", "),
            });
        };
        q[i] = match v {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(x) => *x as f64,
            other => return Err(f.invalid(k, "an angle in degrees", describe(other))),
        }
        .to_radians();
    }
    if let Some(i) = q.iter().position(|x| x.is_nan()) {
        return Err(CellError::MissingField {
            file: f.file(),
            field: format!("{}.{}", f.path(), names[i]),
            expected: "an angle in degrees".into(),
        });
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell_path() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/cell.toml")
    }

    fn text() -> String {
        std::fs::read_to_string(cell_path()).unwrap_or_default()
    }

    fn err_of(text: &str) -> String {
        CellConfig::parse(text, Path::new("models/cell.toml"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    }

    #[test]
    fn the_committed_cell_file_parses() {
        let c = CellConfig::load(&cell_path());
        assert!(c.is_ok(), "{:?}", c.err());
        let Ok(c) = c else { return };
        assert_eq!(c.arms.len(), 2);
        assert_eq!(c.arms[0].name, "left");
        assert!(c.slots.len() >= 4);
        assert!(c.urdf.ends_with("iiwa14.urdf"));
    }

    #[test]
    fn missing_field_names_file_field_and_expectation() {
        let e = err_of(&text().replace("margin_m = 0.02", ""));
        assert!(
            e.contains("models/cell.toml") && e.contains("safety.margin_m") && e.contains("metres"),
            "{e}"
        );
    }

    #[test]
    fn wrong_unit_points_at_the_right_key() {
        let e = err_of(&text().replace("margin_m = 0.02", "margin_mm = 20"));
        assert!(
            e.contains("safety.margin_mm") && e.contains("`margin_m`"),
            "{e}"
        );
    }

    #[test]
    fn unknown_joint_in_home_is_named() {
        let e = err_of(&text().replacen("joint7 = 0.0", "joint8 = 0.0", 1));
        assert!(
            e.contains("joint8") && e.contains("arms[0].home_deg"),
            "{e}"
        );
    }

    #[test]
    fn place_areas_are_read_and_checked() {
        let c = CellConfig::parse(&text(), Path::new("models/cell.toml"));
        let Ok(c) = c else { panic!("{:?}", c.err()) };
        assert!(c.place_areas.len() >= 2, "{:?}", c.place_areas);
        for a in &c.place_areas {
            assert!(a.area() > 0.0 && a.min_separation > 0.0, "{a:?}");
        }
        let empty = text().replacen("name = \"far\"", "name = \"near\"", 1);
        let e = err_of(&empty);
        assert!(
            e.contains("place_areas[1].name") && e.contains("`near` twice"),
            "{e}"
        );
        let e = err_of(&text().replacen("[[place_areas]]", "[[place_areas]]\nwidth_m = 1.0", 1));
        assert!(e.contains("place_areas[0].width_m"), "{e}");
        // Without place areas the file still parses (random tasks then stop at the slots).
        let start = text().find("[[place_areas]]").unwrap_or(0);
        let end = text().find("[grasp]").unwrap_or(0);
        let mut t = text();
        t.replace_range(start..end, "");
        assert_eq!(
            CellConfig::parse(&t, Path::new("c.toml"))
                .map(|c| c.place_areas.len())
                .ok(),
            Some(0)
        );
    }

    #[test]
    fn short_vector_is_rejected() {
        let e =
            err_of(&text().replace("base_xyz_m = [-0.7, 0.0, 0.0]", "base_xyz_m = [-0.7, 0.0]"));
        assert!(
            e.contains("arms[0].base_xyz_m") && e.contains("2 values"),
            "{e}"
        );
    }
}
