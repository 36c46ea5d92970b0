//! The truck's and the boom's drawn shapes: procedural cab, body, wheels, turntable, boom
//! sections and bucket built over the mass model's boxes, from the same scenario numbers. The
//! mass model is unchanged; these shapes are drawn only.

use crate::scenario::settings::RenderSettings;

/// How the truck and the boom are drawn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TruckLook {}

impl TruckLook {
    /// The truck look of `[render]`.
    pub fn from_render(_render: &RenderSettings) -> Self {
        Self {}
    }
}
