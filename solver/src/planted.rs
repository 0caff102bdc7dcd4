//! Planted bugs, for proving that the tests can fail. With the `planted-bugs` feature a test
//! can switch on one known defect at a time for the current thread ([`with`]); each solver
//! stage asks [`is`] at the one place its defect lives. Without the feature [`is`] is a
//! constant `false` and the hooks compile away.

/// The defects a verification suite must catch (each a one-line slip in a physics file).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bug {
    /// Water drag with the wrong sign: c_w rho_w replaced by -c_w rho_w (Eq. 2.3).
    DragSign,
    /// sin(phi) 1 % too large in the rheology (Eq. 2.6).
    SinPhiOnePercent,
    /// P* 1 % too large in the pressure (Eq. 2.5).
    PStarOnePercent,
    /// K one too large in the pressure (Eq. 2.5).
    KOffByOne,
    /// The hourglass constant 1/sqrt(6) doubled ([`crate::strain::HOURGLASS`]).
    HourglassDoubled,
    /// The momentum advection terms of App. B dropped.
    NoMomentumAdvection,
    /// The structure mask one node short: its last node (largest flat index) left free.
    MaskOneNodeShort,
    /// Particles within 1e-3 cells of a cell edge left out of the particle-to-grid map.
    ParticleDroppedAtCellEdge,
    /// The tension cut-off applied where the stress is compressive instead of tensile.
    TensionCutoffInverted,
    /// The time step applied twice in the particle advection (Eq. A.5).
    AdvectionDtTwice,
}

impl Bug {
    pub const ALL: [Bug; 10] = [
        Bug::DragSign,
        Bug::SinPhiOnePercent,
        Bug::PStarOnePercent,
        Bug::KOffByOne,
        Bug::HourglassDoubled,
        Bug::NoMomentumAdvection,
        Bug::MaskOneNodeShort,
        Bug::ParticleDroppedAtCellEdge,
        Bug::TensionCutoffInverted,
        Bug::AdvectionDtTwice,
    ];
}

#[cfg(feature = "planted-bugs")]
thread_local! {
    static ACTIVE: std::cell::Cell<Option<Bug>> = const { std::cell::Cell::new(None) };
}

/// Whether `bug` is planted on this thread.
#[cfg(feature = "planted-bugs")]
#[inline]
pub fn is(bug: Bug) -> bool {
    ACTIVE.with(|a| a.get() == Some(bug))
}

/// Whether `bug` is planted: never, without the `planted-bugs` feature.
#[cfg(not(feature = "planted-bugs"))]
#[inline(always)]
pub const fn is(_bug: Bug) -> bool {
    false
}

/// Run `f` with `bug` planted on this thread (and no other bug).
#[cfg(feature = "planted-bugs")]
pub fn with<T>(bug: Bug, f: impl FnOnce() -> T) -> T {
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            ACTIVE.with(|a| a.set(None));
        }
    }
    ACTIVE.with(|a| a.set(Some(bug)));
    let _reset = Reset;
    f()
}
