//! How a component defined outside apex is evaluated: physics written once,
//! generic over the scalar, behind an object-safe handle.
//!
//! A component trait such as [`MotorModel`](crate::MotorModel) has methods
//! generic over [`Scalar`], so it cannot be a trait object. Each one comes
//! with an object-safe companion (`DynMotor`, ...) whose supertraits
//! (`MotorAt<S>`, ...) instantiate those methods for the number types
//! apex's hot paths use, the [`Native`] ones: `f64`, [`Dual<2>`],
//! [`HyperDual<2>`], [`Dual<5>`] and [`HyperDual<5>`]. A blanket impl gives
//! every implementor of the component trait its companion, so a model
//! author writes the generic physics and nothing else; the handle
//! (`Motor`, ...) holds an `Arc<dyn DynMotor>` and dispatches a call in a
//! native type to its instantiation (the type test is resolved at compile
//! time), which evaluates exactly as a direct call would.
//!
//! Any other number type (num-dual's numbers in the reference derivative
//! paths and the tests) goes through [`compose`]: the component is evaluated
//! once in [`HyperDual<2>`] over its scalar inputs, and the second-order
//! Taylor polynomial of that jet is evaluated in the caller's arithmetic,
//! which gives the exact value, gradient and Hessian of the composition for
//! every number type of order at most two.

use std::any::{Any, TypeId};

use crate::dual::Dual;
use crate::hyperdual::HyperDual;
use crate::scalar::Scalar;

/// `a` as a `B`, when `A` and `B` are the same type (`None` otherwise).
#[inline(always)]
pub fn cast<A: 'static + Copy, B: 'static + Copy>(a: A) -> Option<B> {
    (&a as &dyn Any).downcast_ref::<B>().copied()
}

/// Whether `A` and `B` are the same type.
#[inline(always)]
pub fn same<A: 'static, B: 'static>() -> bool {
    TypeId::of::<A>() == TypeId::of::<B>()
}

/// The `type` tag a description serialises with (`"DqPms"`), or `"?"`.
pub fn variant_name<T: serde::Serialize + ?Sized>(spec: &T) -> String {
    match toml::Value::try_from(spec) {
        Ok(toml::Value::Table(t)) => t
            .get("type")
            .and_then(|v| v.as_str())
            .unwrap_or("?")
            .to_string(),
        _ => "?".to_string(),
    }
}

/// The number types a component's methods are instantiated for behind its
/// handle (see the module documentation).
pub trait Native: Scalar {}
impl Native for f64 {}
impl Native for Dual<2> {}
impl Native for HyperDual<2> {}
impl Native for Dual<5> {}
impl Native for HyperDual<5> {}

/// The seeds of the jet of a component with `N <= 2` scalar inputs.
#[inline]
pub fn seeds<S: Scalar, const N: usize>(x: [S; N]) -> [HyperDual<2>; N] {
    std::array::from_fn(|i| HyperDual::variable(x[i].re(), i))
}

/// `f(x)` in the caller's number type from the jet `f` of a function of
/// `N <= 2` inputs taken at the real parts of `x`: its second-order Taylor
/// polynomial, `f + g . dx + dx^T H dx / 2` with `dx = x - re(x)`, which for
/// a number of order at most two carries exactly the derivatives of the
/// composition.
#[inline]
pub fn compose<S: Scalar, const N: usize>(x: [S; N], f: HyperDual<2>) -> S {
    let dx: [S; N] = std::array::from_fn(|i| x[i] - x[i].re());
    let (g, h) = (f.gradient(), f.hessian());
    let mut out = S::from(f.re);
    for i in 0..N {
        out = out + dx[i] * g[i];
        for j in 0..N {
            out = out + dx[i] * dx[j] * (0.5 * h[i][j]);
        }
    }
    out
}

/// Calls a component method through its handle's trait object in the
/// caller's number type `$S`: the native instantiation when `$S` is one,
/// else the jet in `HyperDual<2>` composed by `$lift(inputs, jet output)`.
/// The object-safe methods take the scalar inputs as one array `$x`.
macro_rules! dispatch {
    ($S:ty, $obj:expr, $At:ident :: $m:ident, $x:expr, [$($p:expr),*], $lift:expr) => {{
        use $crate::dual::Dual;
        use $crate::hyperdual::HyperDual;
        use $crate::open::{cast, same};
        let x = $x;
        if same::<$S, f64>() {
            return cast(<_ as $At<f64>>::$m($obj, cast(x).unwrap() $(, $p)*)).unwrap();
        }
        if same::<$S, Dual<2>>() {
            return cast(<_ as $At<Dual<2>>>::$m($obj, cast(x).unwrap() $(, $p)*)).unwrap();
        }
        if same::<$S, HyperDual<2>>() {
            return cast(<_ as $At<HyperDual<2>>>::$m($obj, cast(x).unwrap() $(, $p)*)).unwrap();
        }
        if same::<$S, Dual<5>>() {
            return cast(<_ as $At<Dual<5>>>::$m($obj, cast(x).unwrap() $(, $p)*)).unwrap();
        }
        if same::<$S, HyperDual<5>>() {
            return cast(<_ as $At<HyperDual<5>>>::$m($obj, cast(x).unwrap() $(, $p)*)).unwrap();
        }
        let jet = <_ as $At<HyperDual<2>>>::$m($obj, $crate::open::seeds(x) $(, $p)*);
        ($lift)(x, jet)
    }};
}
pub(crate) use dispatch;

/// Declares the handle of a component kind: a cheap-to-clone owner of any
/// implementor's trait object. Two handles are equal when their models'
/// `Debug` forms are (every parameter, for derived `Debug`).
///
/// The handle also keeps a copy of apex's own variants (`$Fast`, a `match`
/// over the listed types, `Open` for any other): their calls are static and
/// inline as before the components were opened, where a dynamic call per
/// component costs a third more on the model's cheapest evaluations
/// (docs/performance.md, "open components").
macro_rules! handle {
    ($(#[$doc:meta])* $Handle:ident : $Dyn:ident, $Model:ident, $Fast:ident [$($V:ident),*]) => {
        $(#[$doc])*
        #[derive(Clone)]
        pub struct $Handle {
            open: std::sync::Arc<dyn $Dyn>,
            fast: $Fast,
        }

        /// apex's own variants of the kind, dispatched statically.
        #[derive(Clone, Debug)]
        #[allow(clippy::large_enum_variant)]
        enum $Fast {
            $($V($V),)*
            Open,
        }

        impl $Handle {
            /// The handle of a component model (any crate's).
            pub fn new(model: impl $Model + std::fmt::Debug + Send + Sync + 'static) -> Self {
                let any: &dyn std::any::Any = &model;
                let fast = $(if let Some(m) = any.downcast_ref::<$V>() {
                    $Fast::$V(m.clone())
                } else)* {
                    $Fast::Open
                };
                Self {
                    open: std::sync::Arc::new(model),
                    fast,
                }
            }
        }

        impl std::fmt::Debug for $Handle {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                self.open.fmt(f)
            }
        }

        impl PartialEq for $Handle {
            fn eq(&self, other: &Self) -> bool {
                format!("{:?}", self.open) == format!("{:?}", other.open)
            }
        }
    };
}
pub(crate) use handle;

/// Declares the `typetag` description trait of a component kind: what a
/// car TOML's table deserialises into (its `type` key picks the variant, in
/// apex or in any crate linked into the binary) and what builds the
/// component's handle.
macro_rules! spec_trait {
    ($(#[$doc:meta])* $Spec:ident => $Handle:ident) => {
        $(#[$doc])*
        #[typetag::serde(tag = "type")]
        pub trait $Spec: std::fmt::Debug + Send + Sync + std::any::Any {
            /// The evaluable component.
            fn build(&self) -> $Handle;
            /// Checks the parameters; `section` is the TOML path used in
            /// messages (e.g. `tyres.front`).
            fn validate(&self, section: &str) -> Result<(), $crate::ModelError>;
            /// The simpler relative this component continues from, if any:
            /// a variant whose problem is easier to solve and whose optimum
            /// is near this one's (the Magic Formula tyre's is the linear
            /// tyre of its cornering stiffness). The default homotopy
            /// solves the car with its components' relatives first
            /// ([`Car::simpler_relative`](crate::Car::simpler_relative)).
            fn continues_from(&self) -> Option<Box<dyn $Spec>> {
                None
            }
            /// A boxed copy (makes `Box<dyn Spec>` `Clone`;
            /// [`spec_common!`](crate::spec_common) writes it).
            fn clone_box(&self) -> Box<dyn $Spec>;
            /// `self` as [`Any`](std::any::Any), to read a variant's fields back.
            fn as_any(&self) -> &dyn std::any::Any;
        }

        impl Clone for Box<dyn $Spec> {
            fn clone(&self) -> Self {
                self.clone_box()
            }
        }
    };
}
pub(crate) use spec_trait;

/// The two methods every description trait asks for and every `Clone`
/// variant writes the same way: `spec_common!(MotorSpec);` inside the
/// `impl MotorSpec for MyMotor` block.
#[macro_export]
macro_rules! spec_common {
    ($Spec:ident) => {
        fn clone_box(&self) -> Box<dyn $crate::$Spec> {
            Box::new(self.clone())
        }
        fn as_any(&self) -> &dyn std::any::Any {
            self
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual2SVec64, DualSVec64};

    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y).sin() + x * x * y / (y + 2.0)
    }

    #[test]
    fn composition_is_exact_to_second_order() {
        let (x0, y0) = (0.7, -0.4);
        let [sx, sy] = seeds([x0, y0]);
        let jet = f(sx, sy);
        let x = Dual2SVec64::<2>::from_re(x0).derivative(0);
        let y = Dual2SVec64::<2>::from_re(y0).derivative(1);
        let direct = f(x, y);
        let composed = compose([x, y], jet);
        assert!((direct.re - composed.re).abs() < 1e-15);
        let (dg, cg) = (
            crate::ad::dual2_gradient(&direct),
            crate::ad::dual2_gradient(&composed),
        );
        let (dh, ch) = (
            crate::ad::dual2_hessian(&direct),
            crate::ad::dual2_hessian(&composed),
        );
        for i in 0..2 {
            assert!((dg[i] - cg[i]).abs() < 1e-14);
            for j in 0..2 {
                assert!((dh[i][j] - ch[i][j]).abs() < 1e-14);
            }
        }
        let xd = DualSVec64::<2>::from_re(x0).derivative(0);
        let yd = DualSVec64::<2>::from_re(y0).derivative(1);
        let first = compose([xd, yd], jet);
        let g = crate::ad::dual1_gradient(&first);
        assert!((g[0] - dg[0]).abs() < 1e-14 && (g[1] - dg[1]).abs() < 1e-14);
        assert_eq!(compose::<f64, 2>([x0, y0], jet), jet.re);
    }

    #[test]
    fn casts_only_between_equal_types() {
        assert_eq!(cast::<f64, f64>(2.0), Some(2.0));
        assert_eq!(cast::<f64, Dual<2>>(2.0), None);
        assert!(same::<HyperDual<5>, HyperDual<5>>() && !same::<Dual<2>, Dual<5>>());
    }
}
