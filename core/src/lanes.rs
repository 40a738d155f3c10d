//! Two f64 lanes for the contact kernels: plain arrays whose every operation is one
//! IEEE operation per lane, which the compiler maps onto the target's 128-bit vector
//! unit (SSE2 natively, `simd128` in wasm). There is no fused multiply–add and no
//! reassociation, so each lane computes exactly what the scalar code computes, bit
//! for bit, on every target; two independent contacts then share one chain of
//! operations.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// Lanes per vector.
pub const LANES: usize = 2;

/// Two f64 values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub struct F2(pub [f64; LANES]);

/// A lane-wise condition.
#[derive(Clone, Copy, Debug)]
pub struct M2(pub [bool; LANES]);

macro_rules! lanewise {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for F2 {
            type Output = F2;
            #[inline(always)]
            fn $f(self, b: F2) -> F2 {
                F2([self.0[0] $op b.0[0], self.0[1] $op b.0[1]])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F2 {
    type Output = F2;
    #[inline(always)]
    fn neg(self) -> F2 {
        F2([-self.0[0], -self.0[1]])
    }
}

impl F2 {
    /// Both lanes `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> F2 {
        F2([x; LANES])
    }

    /// Lane-wise square root (correctly rounded, as IEEE requires).
    #[inline(always)]
    pub fn sqrt(self) -> F2 {
        F2([self.0[0].sqrt(), self.0[1].sqrt()])
    }

    /// Lane-wise |x|.
    #[inline(always)]
    pub fn abs(self) -> F2 {
        F2([self.0[0].abs(), self.0[1].abs()])
    }

    /// Lane-wise self < b.
    #[inline(always)]
    pub fn lt(self, b: F2) -> M2 {
        M2([self.0[0] < b.0[0], self.0[1] < b.0[1]])
    }

    /// Lane-wise self > b.
    #[inline(always)]
    pub fn gt(self, b: F2) -> M2 {
        b.lt(self)
    }

    /// Lane-wise self ≥ b.
    #[inline(always)]
    pub fn ge(self, b: F2) -> M2 {
        M2([self.0[0] >= b.0[0], self.0[1] >= b.0[1]])
    }

    /// Lane-wise self ≠ b.
    #[inline(always)]
    pub fn ne(self, b: F2) -> M2 {
        M2([self.0[0] != b.0[0], self.0[1] != b.0[1]])
    }
}

impl M2 {
    /// Lane-wise `if self { a } else { b }`.
    #[inline(always)]
    pub fn select(self, a: F2, b: F2) -> F2 {
        F2([
            if self.0[0] { a.0[0] } else { b.0[0] },
            if self.0[1] { a.0[1] } else { b.0[1] },
        ])
    }

    /// Whether every lane holds.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0[0] & self.0[1]
    }

    /// Whether any lane holds.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0[0] | self.0[1]
    }
}

/// Two 3-vectors, a component per [`F2`].
#[derive(Clone, Copy, Debug, Default)]
pub struct V2 {
    /// x of each lane.
    pub x: F2,
    /// y of each lane.
    pub y: F2,
    /// z of each lane.
    pub z: F2,
}

impl V2 {
    /// Both lanes `v`.
    #[inline(always)]
    pub fn splat(v: glam::DVec3) -> V2 {
        V2 {
            x: F2::splat(v.x),
            y: F2::splat(v.y),
            z: F2::splat(v.z),
        }
    }

    /// Lanes `a` and `b`.
    #[inline(always)]
    pub fn pair(a: glam::DVec3, b: glam::DVec3) -> V2 {
        V2 {
            x: F2([a.x, b.x]),
            y: F2([a.y, b.y]),
            z: F2([a.z, b.z]),
        }
    }

    /// Lane `l` as a vector.
    #[inline(always)]
    pub fn lane(self, l: usize) -> glam::DVec3 {
        glam::DVec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// a·b, in glam's order: (ax bx + ay by) + az bz.
    #[inline(always)]
    pub fn dot(self, b: V2) -> F2 {
        self.x * b.x + self.y * b.y + self.z * b.z
    }

    /// a × b, in glam's order.
    #[inline(always)]
    pub fn cross(self, b: V2) -> V2 {
        V2 {
            x: self.y * b.z - b.y * self.z,
            y: self.z * b.x - b.z * self.x,
            z: self.x * b.y - b.x * self.y,
        }
    }

    /// Each component times the lane's scalar `s`.
    #[inline(always)]
    pub fn scale(self, s: F2) -> V2 {
        V2 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// Each component divided by the lane's scalar `s`.
    #[inline(always)]
    pub fn over(self, s: F2) -> V2 {
        V2 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }

    /// Lane-wise `if m { a } else { b }`.
    #[inline(always)]
    pub fn select(m: M2, a: V2, b: V2) -> V2 {
        V2 {
            x: m.select(a.x, b.x),
            y: m.select(a.y, b.y),
            z: m.select(a.z, b.z),
        }
    }
}

impl Add for V2 {
    type Output = V2;
    #[inline(always)]
    fn add(self, b: V2) -> V2 {
        V2 {
            x: self.x + b.x,
            y: self.y + b.y,
            z: self.z + b.z,
        }
    }
}

impl Sub for V2 {
    type Output = V2;
    #[inline(always)]
    fn sub(self, b: V2) -> V2 {
        V2 {
            x: self.x - b.x,
            y: self.y - b.y,
            z: self.z - b.z,
        }
    }
}

impl Neg for V2 {
    type Output = V2;
    #[inline(always)]
    fn neg(self) -> V2 {
        V2 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}
