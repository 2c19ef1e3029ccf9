//! The sphere–sphere contact law as the DEM runs it: `Ig2_Sphere_Sphere_ScGeom` +
//! `Law2_ScGeom_FrictPhys_CundallStrack` on four contacts at a time, in one AVX register where
//! the CPU has AVX (checked at run time; the code is compiled for it in a `target_feature`
//! function), else in two SSE2 registers side by side ([`F4Avx`], [`F4`]).
//!
//! Per lane this is [`sphere_sphere_step`](super::contact::sphere_sphere_step) operation for
//! operation, so the same bits on either lane type; `pairs.rs`'s tests hold all three to that.
//! The scalar function stays the readable reference; this file is the fast copy of it.
//!
//! It owns the record of one contact as the law reads it ([`Contact`], [`PairState`]), the
//! law over a list of such records ([`law`]) and the interface its forces leave by ([`Sink`]).
//! It must not decide which pairs are in contact (that is `pairs.rs`: the law only reports the
//! contacts that opened), nor where the forces are added (that is the [`Sink`]'s).

use super::contact::ContactState;
#[cfg(target_arch = "x86_64")]
use super::lanes::F4Avx;
use super::lanes::{prefetch, Lanes, Vl, F4};
use super::material::ContactPhysics;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// How many contacts ahead the contact law prefetches sphere data, where asked (see
/// `pairs.rs`, which asks from a number of spheres up).
const PREFETCH_AHEAD: usize = 7;

/// The state of one sphere–sphere contact (the fields of Yade's `ScGeom` and `FrictPhys` that
/// persist from step to step).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PairState {
    /// Unit normal from sphere i to sphere j at the last step (zero on a new contact).
    pub normal: [f64; 3],
    /// Shear force (Yade's `shearForce`, the force on j's side), in the tangent plane.
    pub shear: [f64; 3],
    pub penetration: f64,
    pub phys: ContactPhysics,
}

impl PairState {
    pub fn to_contact(self) -> ContactState {
        ContactState {
            active: true,
            phys: self.phys,
            normal: V3::from(self.normal),
            penetration: self.penetration,
            shear_force: V3::from(self.shear),
        }
    }
}

/// One contact: its pair, its spheres, where its forces go on the parallel path, its state.
/// The law reads the spheres and the state and writes the state, record after record; the pair
/// and the slot ride along for the list (`pairs.rs`) and the parallel path (`parallel.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Contact {
    pub pair: u32,
    pub i: u32,
    pub j: u32,
    /// Slot of the contact's forces on the parallel path when i or j is a shared body, else
    /// [`NO_SLOT`](super::parallel::NO_SLOT).
    pub slot: u32,
    pub state: PairState,
}

/// Force of one contact at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct PairForce {
    /// On sphere i (sphere j receives the opposite).
    pub force: [f64; 3],
    pub torque_i: [f64; 3],
    pub torque_j: [f64; 3],
}

/// Read-only views of the sphere arrays a step needs, all of one length.
#[derive(Clone, Copy)]
pub(crate) struct Bodies<'a> {
    pos: &'a [V3],
    radius: &'a [f64],
    vel: &'a [V3],
    ang_vel: &'a [V3],
}

impl<'a> Bodies<'a> {
    pub fn new(pos: &'a [V3], radius: &'a [f64], vel: &'a [V3], ang_vel: &'a [V3]) -> Self {
        let n = pos.len();
        assert!(radius.len() == n && vel.len() == n && ang_vel.len() == n);
        Bodies {
            pos,
            radius,
            vel,
            ang_vel,
        }
    }
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn pos(&self) -> &'a [V3] {
        self.pos
    }
    pub fn radius(&self) -> &'a [f64] {
        self.radius
    }
}

/// Where the contact law's forces go: `put(contact, force)` for each contact in pair order,
/// `None` for a contact that opened.
pub(super) trait Sink {
    fn put(&mut self, c: &Contact, f: Option<PairForce>);
}

/// Forces of `N` contacts, one per lane.
struct LaneForces<L> {
    /// Force on sphere i.
    force: Vl<L>,
    torque_i: Vl<L>,
    torque_j: Vl<L>,
    /// Bit k set: the contact of lane k has opened (`un < 0`) and is erased.
    erased: u32,
}

/// Per lane, the 3-vector of `v`.
#[inline(always)]
fn unpack<L: Lanes<N>, const N: usize>(v: &Vl<L>) -> [[f64; 3]; N] {
    let (x, y, z) = (v.x.to_array(), v.y.to_array(), v.z.to_array());
    std::array::from_fn(|k| [x[k], y[k], z[k]])
}

impl<L> LaneForces<L> {
    #[inline(always)]
    fn lanes<const N: usize>(&self) -> [PairForce; N]
    where
        L: Lanes<N>,
    {
        let (f, ti, tj) = (
            unpack(&self.force),
            unpack(&self.torque_i),
            unpack(&self.torque_j),
        );
        std::array::from_fn(|k| PairForce {
            force: f[k],
            torque_i: ti[k],
            torque_j: tj[k],
        })
    }
}

/// The contact law on contacts `ks` of `contacts` (a contact may come more than once: the
/// lanes past the end of a list repeat its last contact). Updates their states (an opened
/// contact's is left for the caller) and returns their forces.
///
/// Per lane this is [`sphere_sphere_step`](super::contact::sphere_sphere_step) operation for
/// operation (so the same bits): the ratcheting-free relative velocity, the shear force rotated with the contact
/// (orthonormal axis `n_old × n`, twist `½ dt n_old·(ω_i + ω_j)`), `Fs −= ks Δus`, the Coulomb
/// cap `|Fs| ≤ |Fn| tan φ`, and the torques `(r − un/2) n × F`.
///
/// # Safety
/// Every index of `ks` must be below `contacts.len()`, and every sphere index of the contacts
/// below `b.len()`.
#[inline(always)]
unsafe fn contact_lanes<L: Lanes<N>, const N: usize>(
    contacts: &mut [Contact],
    b: &Bodies,
    ks: [usize; N],
    dt: f64,
) -> LaneForces<L> {
    let (ii, jj) = (
        ks.map(|k| contacts.get_unchecked(k).i as usize),
        ks.map(|k| contacts.get_unchecked(k).j as usize),
    );
    let s = |l: usize| &contacts.get_unchecked(ks[l]).state;
    let kn = L::from_fn(|l| s(l).phys.kn);
    let ks_ = L::from_fn(|l| s(l).phys.ks);
    let tan_phi = L::from_fn(|l| s(l).phys.tan_phi);
    let o = Vl {
        x: L::from_fn(|l| s(l).normal[0]),
        y: L::from_fn(|l| s(l).normal[1]),
        z: L::from_fn(|l| s(l).normal[2]),
    };
    let mut shear = Vl {
        x: L::from_fn(|l| s(l).shear[0]),
        y: L::from_fn(|l| s(l).shear[1]),
        z: L::from_fn(|l| s(l).shear[2]),
    };
    let x1: Vl<L> = Vl::gather(b.pos.as_ptr(), ii);
    let x2: Vl<L> = Vl::gather(b.pos.as_ptr(), jj);
    let r1 = L::from_fn(|l| *b.radius.get_unchecked(ii[l]));
    let r2 = L::from_fn(|l| *b.radius.get_unchecked(jj[l]));
    let branch = x2 - x1;
    let dist = branch.dot(&branch).sqrt();
    let inv = L::splat(1.0) / dist;
    let n = branch.scale(inv);
    let pen = r1 + r2 - dist;
    let fn_mag = kn * pen;
    let normal_force = n.scale(fn_mag);
    // the stored shear force, rotated with the contact plane: Fs −= Fs × (o × n), then
    // Fs −= Fs × (½ dt (o·(ω1 + ω2)) o), o the normal of the last step
    let w1: Vl<L> = Vl::gather(b.ang_vel.as_ptr(), ii);
    let w2: Vl<L> = Vl::gather(b.ang_vel.as_ptr(), jj);
    let orthonormal = o.cross(&n);
    let angle = L::splat(dt * 0.5) * o.dot(&(w1 + w2));
    let twist = o.scale(angle);
    shear = shear - shear.cross(&orthonormal);
    shear = shear - shear.cross(&twist);
    // ratcheting-free relative velocity: α (v2 − v1) + ω2 × (−r2 n) − ω1 × (r1 n), written
    // α (v2 − v1) + n × (r1 ω1 + r2 ω2), tangential
    let alpha = (r1 + r2) * inv;
    let v1: Vl<L> = Vl::gather(b.vel.as_ptr(), ii);
    let v2: Vl<L> = Vl::gather(b.vel.as_ptr(), jj);
    let mut rel = (v2 - v1).scale(alpha) + n.cross(&(w1.scale(r1) + w2.scale(r2)));
    rel = rel - n.scale(n.dot(&rel));
    shear = shear - rel.scale(L::splat(dt) * ks_);
    // Coulomb: |Fs| ≤ |Fn| tan φ, |Fn| = kn un (a zero friction angle zeroes the shear force
    // outright)
    let max_fs = (fn_mag * fn_mag) * (tan_phi * tan_phi);
    let fs2 = shear.dot(&shear);
    let slip = fs2.gt(max_fs);
    // every lane scaled, by exactly 1 where it does not slip: no branch to mispredict
    let k = L::select(slip, (max_fs / fs2).sqrt(), L::splat(1.0));
    shear = shear.scale(k);
    let frictionless = tan_phi.eq(L::splat(0.0));
    if L::bits(frictionless) != 0 {
        shear = Vl {
            x: L::zero_or(frictionless, shear.x),
            y: L::zero_or(frictionless, shear.y),
            z: L::zero_or(frictionless, shear.z),
        };
    }
    let (nl, sl, pl) = (unpack(&n), unpack(&shear), pen.to_array());
    for lane in 0..N {
        let st = &mut contacts.get_unchecked_mut(ks[lane]).state;
        st.normal = nl[lane];
        st.penetration = pl[lane];
        st.shear = sl[lane];
    }
    let force = -normal_force - shear;
    let nxf = n.cross(&force);
    let half = L::splat(0.5);
    LaneForces {
        force,
        torque_i: nxf.scale(r1 - half * pen),
        torque_j: nxf.scale(r2 - half * pen),
        erased: L::bits(pen.lt(L::splat(0.0))),
    }
}

/// The contact law on `contacts`, four at a time (AVX lanes where `avx`); `sink.put(contact,
/// force)` receives each force in list order, or `None` for a contact that opened, whose place
/// in `contacts` is then pushed on `died` (its state is left for the caller to erase).
/// `prefetch`: fetch the data of the spheres `j` a few contacts ahead (the spheres `i` come in
/// order, which the hardware prefetcher follows). The lane type changes the speed only, never
/// the bits.
///
/// # Safety
/// Every sphere index of the contacts must be below `b.len()`; `avx` only where the CPU has
/// AVX.
#[inline(always)]
pub(super) unsafe fn law(
    contacts: &mut [Contact],
    died: &mut Vec<u32>,
    avx: bool,
    prefetch: bool,
    b: &Bodies,
    dt: f64,
    sink: &mut impl Sink,
) {
    #[cfg(target_arch = "x86_64")]
    if avx {
        return if prefetch {
            law_avx::<true>(contacts, died, b, dt, sink)
        } else {
            law_avx::<false>(contacts, died, b, dt, sink)
        };
    }
    let _ = avx;
    if prefetch {
        law_lanes::<F4, true>(contacts, died, b, dt, sink)
    } else {
        law_lanes::<F4, false>(contacts, died, b, dt, sink)
    }
}

/// [`law_lanes`] compiled with AVX, on AVX lanes.
///
/// # Safety
/// As [`law`]; the CPU must have AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn law_avx<const PREFETCH: bool>(
    contacts: &mut [Contact],
    died: &mut Vec<u32>,
    b: &Bodies,
    dt: f64,
    sink: &mut impl Sink,
) {
    law_lanes::<F4Avx, PREFETCH>(contacts, died, b, dt, sink)
}

/// The contact law on lanes `L`, four contacts at a time.
///
/// # Safety
/// As [`law`].
#[inline(always)]
unsafe fn law_lanes<L: Lanes<4>, const PREFETCH: bool>(
    contacts: &mut [Contact],
    died: &mut Vec<u32>,
    b: &Bodies,
    dt: f64,
    sink: &mut impl Sink,
) {
    const N: usize = 4;
    let count = contacts.len();
    let mut k = 0;
    while k < count {
        let ks: [usize; N] = std::array::from_fn(|l| (k + l).min(count - 1));
        if PREFETCH {
            for l in 0..N {
                let q = k + PREFETCH_AHEAD + l;
                if q < count {
                    let j = contacts.get_unchecked(q).j as usize;
                    prefetch(b.pos.as_ptr().add(j));
                    prefetch(b.vel.as_ptr().add(j));
                    prefetch(b.ang_vel.as_ptr().add(j));
                    prefetch(b.radius.as_ptr().add(j));
                }
            }
        }
        let lanes = contact_lanes::<L, N>(contacts, b, ks, dt);
        let forces: [PairForce; N] = lanes.lanes();
        for (lane, f) in forces.iter().enumerate().take((count - k).min(N)) {
            let c = contacts.get_unchecked(k + lane);
            if lanes.erased & (1 << lane) != 0 {
                died.push((k + lane) as u32);
                sink.put(c, None);
            } else {
                sink.put(c, Some(*f));
            }
        }
        k += N;
    }
}
