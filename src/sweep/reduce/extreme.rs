//! Extremes with the pose that reaches them: ties go to the smaller pose index, so merging is
//! order-free.

use serde::{Deserialize, Serialize};

/// A value and the flat index of the pose that reaches it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    pub value: f64,
    pub index: u64,
}

/// Raw extreme for the hot loop: `index == u64::MAX` means none yet.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ext {
    pub(super) value: f64,
    pub(super) index: u64,
}

impl Ext {
    pub(super) const NONE_MIN: Ext = Ext {
        value: f64::INFINITY,
        index: u64::MAX,
    };
    pub(super) const NONE_MAX: Ext = Ext {
        value: f64::NEG_INFINITY,
        index: u64::MAX,
    };
    #[inline(always)]
    pub(super) fn min(&mut self, v: f64, i: u64) {
        if v < self.value || (v == self.value && i < self.index) {
            self.value = v;
            self.index = i;
        }
    }
    #[inline(always)]
    pub(super) fn max(&mut self, v: f64, i: u64) {
        if v > self.value || (v == self.value && i < self.index) {
            self.value = v;
            self.index = i;
        }
    }
    pub(super) fn out(self) -> Option<Extreme> {
        (self.index != u64::MAX).then_some(Extreme {
            value: self.value,
            index: self.index,
        })
    }
}

pub(super) fn merge_min(a: Option<Extreme>, b: Option<Extreme>) -> Option<Extreme> {
    match (a, b) {
        (Some(x), Some(y)) => Some(
            if y.value < x.value || (y.value == x.value && y.index < x.index) {
                y
            } else {
                x
            },
        ),
        (x, None) => x,
        (None, y) => y,
    }
}

pub(super) fn merge_max(a: Option<Extreme>, b: Option<Extreme>) -> Option<Extreme> {
    match (a, b) {
        (Some(x), Some(y)) => Some(
            if y.value > x.value || (y.value == x.value && y.index < x.index) {
                y
            } else {
                x
            },
        ),
        (x, None) => x,
        (None, y) => y,
    }
}
