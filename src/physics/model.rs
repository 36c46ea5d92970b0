//! Validated physics inputs. Built once by [`crate::scenario`] from a scenario file; every
//! value here is finite and inside its documented range.

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// The four support positions, in a fixed order used by every array in the crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelId {
    FrontLeft,
    FrontRight,
    RearLeft,
    RearRight,
}

impl WheelId {
    pub const ALL: [WheelId; 4] = [
        WheelId::FrontLeft,
        WheelId::FrontRight,
        WheelId::RearLeft,
        WheelId::RearRight,
    ];

    pub fn name(self) -> &'static str {
        match self {
            WheelId::FrontLeft => "front_left",
            WheelId::FrontRight => "front_right",
            WheelId::RearLeft => "rear_left",
            WheelId::RearRight => "rear_right",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn is_front(self) -> bool {
        matches!(self, WheelId::FrontLeft | WheelId::FrontRight)
    }
}

/// Which variable of the pose drives a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseVar {
    Theta1,
    Theta2,
    Theta3,
    Theta4,
    Ext,
}

impl PoseVar {
    pub const ALL: [PoseVar; 5] = [
        PoseVar::Theta1,
        PoseVar::Theta2,
        PoseVar::Theta3,
        PoseVar::Theta4,
        PoseVar::Ext,
    ];

    /// The name users write, with its unit (`theta1_deg`, `ext_m`).
    pub(crate) fn field_name(self) -> &'static str {
        match self {
            PoseVar::Theta1 => "theta1_deg",
            PoseVar::Theta2 => "theta2_deg",
            PoseVar::Theta3 => "theta3_deg",
            PoseVar::Theta4 => "theta4_deg",
            PoseVar::Ext => "ext_m",
        }
    }

    pub fn is_angle(self) -> bool {
        !matches!(self, PoseVar::Ext)
    }
}

/// A boom pose. Angles in radians, extension in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub theta1_rad: f64,
    pub theta2_rad: f64,
    pub theta3_rad: f64,
    pub theta4_rad: f64,
    pub ext_m: f64,
}

impl Pose {
    pub fn get(&self, var: PoseVar) -> f64 {
        match var {
            PoseVar::Theta1 => self.theta1_rad,
            PoseVar::Theta2 => self.theta2_rad,
            PoseVar::Theta3 => self.theta3_rad,
            PoseVar::Theta4 => self.theta4_rad,
            PoseVar::Ext => self.ext_m,
        }
    }

    pub fn set(&mut self, var: PoseVar, value: f64) {
        match var {
            PoseVar::Theta1 => self.theta1_rad = value,
            PoseVar::Theta2 => self.theta2_rad = value,
            PoseVar::Theta3 => self.theta3_rad = value,
            PoseVar::Theta4 => self.theta4_rad = value,
            PoseVar::Ext => self.ext_m = value,
        }
    }

    /// The value in user units: degrees for angles, metres for the extension.
    pub(crate) fn get_user(&self, var: PoseVar) -> f64 {
        if var.is_angle() {
            self.get(var).to_degrees()
        } else {
            self.get(var)
        }
    }
}

/// Joint limits per pose variable, `[min, max]` in radians (angles) or metres (extension).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseLimits {
    pub theta1_rad: [f64; 2],
    pub theta2_rad: [f64; 2],
    pub theta3_rad: [f64; 2],
    pub theta4_rad: [f64; 2],
    pub ext_m: [f64; 2],
}

impl PoseLimits {
    pub fn get(&self, var: PoseVar) -> [f64; 2] {
        match var {
            PoseVar::Theta1 => self.theta1_rad,
            PoseVar::Theta2 => self.theta2_rad,
            PoseVar::Theta3 => self.theta3_rad,
            PoseVar::Theta4 => self.theta4_rad,
            PoseVar::Ext => self.ext_m,
        }
    }

    /// The first variable of `pose` outside its limits, if any (a small tolerance absorbs
    /// degree/radian round trips).
    pub(crate) fn violation(&self, pose: &Pose) -> Option<PoseVar> {
        PoseVar::ALL.into_iter().find(|&v| {
            let [lo, hi] = self.get(v);
            let x = pose.get(v);
            let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
            x < lo - tol || x > hi + tol
        })
    }
}

/// How a drawn and collided part is shaped. Both fill the part's box; a cylinder's axis is the
/// box's local z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    #[default]
    Box,
    Cylinder,
}

/// An axis-aligned box in some frame, with the mass it carries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solid {
    pub name: String,
    pub mass_kg: f64,
    /// Centre of mass in the owning frame.
    pub com: DVec3,
    pub box_min: DVec3,
    pub box_max: DVec3,
    pub shape: ShapeKind,
    pub color_rgb: [f32; 3],
}

/// A joint of the boom chain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Joint {
    /// Rotation about a unit axis of the parent frame by `var + offset_rad`.
    Revolute {
        axis: DVec3,
        var: PoseVar,
        offset_rad: f64,
    },
    /// Translation along a unit axis of the parent frame by `var`.
    Prismatic { axis: DVec3, var: PoseVar },
    /// Rigidly attached.
    Fixed,
}

/// One link of the serial chain: its frame is `parent * translate(origin) * joint(q)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Link {
    pub joint: Joint,
    /// Where the joint sits, in the parent link's frame (the turntable's parent is the mount).
    pub origin_in_parent: DVec3,
    pub solid: Solid,
    /// The bucket: the payload's mass sits at this link's centre of mass.
    pub carries_payload: bool,
}

/// The boom: a serial chain mounted on the truck bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boom {
    /// Turntable centre on the bed, in the truck frame.
    pub mount_in_truck: DVec3,
    pub links: Vec<Link>,
    pub payload_kg: f64,
    pub rated_platform_load_kg: f64,
    pub limits: PoseLimits,
}

/// How a tire's deflection follows its load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum DeflectionModel {
    /// MODEL.md eq. 3: delta = W / (pi P0 sqrt(D sw)).
    Wong,
    /// A maker's chart: deflection against load, strictly increasing, linear in between.
    Table {
        load_n: Vec<f64>,
        deflection_m: Vec<f64>,
    },
}

/// Tire operating mode: chosen by eq. 1 or forced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeSetting {
    #[default]
    Auto,
    Elastic,
    Rigid,
}

impl ModeSetting {
    /// The name as the scenario file spells it (`auto`, `elastic`, `rigid`).
    pub fn name(self) -> &'static str {
        match self {
            ModeSetting::Auto => "auto",
            ModeSetting::Elastic => "elastic",
            ModeSetting::Rigid => "rigid",
        }
    }
}

/// The mode a tire runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TireMode {
    Rigid,
    Elastic,
}

impl TireMode {
    pub fn name(self) -> &'static str {
        match self {
            TireMode::Rigid => "rigid",
            TireMode::Elastic => "elastic",
        }
    }
}

/// Which formula gives the soil reaction on the entry arc (MODEL.md eq. 9 or 9').
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EntryArcModel {
    /// Eq. 9 of the reference study (z^n replaced by z h^(n-1)); exact only for n = 1.
    Paper,
    /// Eq. 9': the exact integral of the same pressure over the same parabola.
    #[default]
    Exact,
}

impl EntryArcModel {
    /// The name as the scenario file spells it (`paper`, `exact`).
    pub fn name(self) -> &'static str {
        match self {
            EntryArcModel::Paper => "paper",
            EntryArcModel::Exact => "exact",
        }
    }
}

/// A tire as the soil sees it. A dual pair is one tire of twice the section width.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tire {
    pub name: String,
    pub diameter_m: f64,
    /// Section width of one tire.
    pub single_section_width_m: f64,
    pub section_height_m: f64,
    pub inflation_pressure_pa: f64,
    pub carcass_pressure_pa: f64,
    /// Flexing-resistance constant k_e: 7 radial, 15 bias ply.
    pub k_e: f64,
    pub dual: bool,
    pub mode: ModeSetting,
    pub deflection: DeflectionModel,
    /// Vertical stiffness of one tire on a hard surface (N/m); a dual pair has twice it.
    pub vertical_stiffness_n_per_m: f64,
}

impl Tire {
    /// The width the soil sees: twice the single width for a dual pair.
    pub fn section_width_m(&self) -> f64 {
        if self.dual {
            2.0 * self.single_section_width_m
        } else {
            self.single_section_width_m
        }
    }

    pub fn radius_m(&self) -> f64 {
        0.5 * self.diameter_m
    }

    /// Stiffness of the position (both tires of a dual pair).
    pub(crate) fn position_stiffness_n_per_m(&self) -> f64 {
        if self.dual {
            2.0 * self.vertical_stiffness_n_per_m
        } else {
            self.vertical_stiffness_n_per_m
        }
    }
}

/// Bekker/Wong soil parameters, SI: kc in N/m^(n+1), kphi in N/m^(n+2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Soil {
    pub name: String,
    pub n: f64,
    pub kc: f64,
    pub kphi: f64,
    pub cohesion_pa: f64,
    pub friction_angle_rad: f64,
    /// Bulk unit weight (N/m^3), used only by the bulldozing term.
    pub unit_weight_n_per_m3: f64,
}

impl Soil {
    /// Bekker's pressure-sinkage modulus kc/divisor + kphi (N/m^(n+2)).
    pub(crate) fn modulus(&self, divisor_m: f64) -> f64 {
        self.kc / divisor_m + self.kphi
    }
}

/// The ground plane under the truck.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Ground {
    /// Side tilt: positive when the truck's left side is lower.
    pub side_tilt_rad: f64,
    /// Fore-aft inclination: positive when the front is higher (nose up).
    pub inclination_rad: f64,
}

/// One support position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wheel {
    pub id: WheelId,
    /// Ground contact point in the truck frame (z = 0 is the ground plane).
    pub contact_in_truck: DVec2,
    /// Index into [`Machine::tires`].
    pub tire: usize,
    pub suspension_stiffness_n_per_m: f64,
    /// Axle, hub and tire mass of this position, at the wheel centre.
    pub unsprung_mass_kg: f64,
    pub driven: bool,
}

/// Model options that belong to the study, not to the machine.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelOptions {
    pub entry_arc: EntryArcModel,
    /// Bekker's bulldozing resistance (off by default, as in the reference study).
    pub bulldozing: bool,
    /// Coupled sinkage (MODEL.md section 8): lower each ground point by its wheel's sinkage and
    /// re-solve statics and tires to a fixed point. Off by default: the study computes the
    /// loads on a hard surface.
    #[serde(default)]
    pub sinkage_in_statics: bool,
}

/// Everything about the machine and its situation that does not change with the pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    pub wheels: [Wheel; 4],
    pub tires: Vec<Tire>,
    /// Sprung parts of the truck (frame, cab, body...), in the truck frame.
    pub parts: Vec<Solid>,
    pub boom: Boom,
    pub ground_clearance_m: f64,
    pub soil: Soil,
    pub ground: Ground,
    pub options: ModelOptions,
}

impl Machine {
    pub fn tire_of(&self, wheel: WheelId) -> &Tire {
        &self.tires[self.wheels[wheel.index()].tire]
    }

    /// Series spring of tire (position) and suspension: 1 / (1/k_tire + 1/k_susp).
    pub fn support_stiffness_n_per_m(&self, wheel: WheelId) -> f64 {
        let w = &self.wheels[wheel.index()];
        let kt = self.tire_of(wheel).position_stiffness_n_per_m();
        1.0 / (1.0 / kt + 1.0 / w.suspension_stiffness_n_per_m)
    }

    /// Wheel centre in the truck frame.
    pub(crate) fn wheel_centre_in_truck(&self, wheel: WheelId) -> DVec3 {
        let w = &self.wheels[wheel.index()];
        w.contact_in_truck.extend(self.tire_of(wheel).radius_m())
    }
}

#[cfg(test)]
mod tests {
    use super::{EntryArcModel, ModeSetting};
    use std::collections::BTreeMap;

    #[test]
    fn setting_names_are_the_file_spellings() {
        for m in [ModeSetting::Auto, ModeSetting::Elastic, ModeSetting::Rigid] {
            let toml = toml::to_string(&BTreeMap::from([("m", m)])).unwrap();
            assert_eq!(toml.trim(), format!("m = \"{}\"", m.name()));
        }
        for e in [EntryArcModel::Paper, EntryArcModel::Exact] {
            let toml = toml::to_string(&BTreeMap::from([("e", e)])).unwrap();
            assert_eq!(toml.trim(), format!("e = \"{}\"", e.name()));
        }
    }
}
