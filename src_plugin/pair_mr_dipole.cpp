#include "pair_mr_dipole.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"

#include "fix_mr_magnetize.h"
#include "mr_args.h"
#include "mr_dipole.h"
#include "mr_magnetization.h"
#include "mr_register.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/dipole";
}

PairMRDipole::PairMRDipole(LAMMPS *lmp)
    : Pair(lmp), cutoff_factor_(6.0), torque_(true), every_(1), halo_mode_(HALO_AUTO),
      halo_(false), last_eval_(-1), saved_eng_(0.0), fix_moment_(0), stride_(0),
      own_newton_(false), aligned_(false), comm_eatom_(false), comm_vatom_(false), ntotal_(0),
      hbuilt_(-1)
{
  single_enable = 0;
  restartinfo = 1;
  comm_reverse = comm_reverse_off = 13;  // force, torque, and per-atom energy/virial
  one_coeff = 1;
  // the virial is tallied per pair: with the own halo the forces on the atoms
  // of other ranks' images are not stored, so f.r would miss them
  no_virial_fdotr_compute = 1;
}

PairMRDipole::~PairMRDipole()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairMRDipole::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) setflag[i][j] = 0;
}

void PairMRDipole::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "cutoff_factor") == 0) {
      cutoff_factor_ = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(cutoff_factor_ > 2.0))
        MR_FAIL(lmp, "%s: cutoff_factor must be > 2 (the cutoff is cutoff_factor (R_i+R_j)/2, "
                "so 2 or less lies inside contact), got %g", STYLE, cutoff_factor_);
      iarg += 2;
    } else if (strcmp(kw, "torque") == 0) {
      torque_ = MR::parse_yes_no(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else if (strcmp(kw, "every") == 0) {
      every_ = MR::parse_int(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (every_ < 1) MR_FAIL(lmp, "%s: every must be >= 1, got %d", STYLE, every_);
      iarg += 2;
    } else if (strcmp(kw, "halo") == 0) {
      const char *v = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(v, "auto") == 0) halo_mode_ = HALO_AUTO;
      else if (strcmp(v, "yes") == 0) halo_mode_ = HALO_YES;
      else if (strcmp(v, "no") == 0) halo_mode_ = HALO_NO;
      else MR_FAIL(lmp, "%s: halo must be auto, yes or no, got '%s'", STYLE, v);
      iarg += 2;
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s' (cutoff_factor, torque, every, halo)", STYLE, kw);
    }
  }
}

void PairMRDipole::coeff(int narg, char **arg)
{
  if (narg != 2)
    MR_FAIL(lmp, "%s: pair_coeff takes no parameters ('pair_coeff * *'), got %d extra ('%s'%s); "
            "the magnetic atoms are the groups of fix mr/magnetize", STYLE, narg - 2,
            narg > 2 ? arg[2] : "", narg > 3 ? " ..." : "");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  force->bounds(arg[0], atom->ntypes, ilo, ihi);
  force->bounds(arg[1], atom->ntypes, jlo, jhi);
  for (int i = ilo; i <= ihi; ++i)
    for (int j = (jlo > i ? jlo : i); j <= jhi; ++j) setflag[i][j] = 1;
}

void PairMRDipole::init_style()
{
  if (!atom->radius_flag)
    MR_FAIL(lmp, "%s requires per-atom radius (atom_style sphere or granular)", STYLE);
  if (torque_ && !atom->torque_flag)
    MR_FAIL(lmp, "%s with torque yes requires per-atom torque (atom_style sphere or granular), "
            "or use torque no", STYLE);

  fix_magnetize_.clear();
  for (int ifix = 0; ifix < modify->nfix; ++ifix)
    if (strcmp(modify->fix[ifix]->style, "mr/magnetize") == 0)
      fix_magnetize_.push_back(static_cast<FixMRMagnetize *>(modify->fix[ifix]));
  if (fix_magnetize_.empty())
    MR_FAIL(lmp, "%s requires a fix mr/magnetize (it sets the moments)", STYLE);
  fix_moment_ = static_cast<FixPropertyAtom *>(modify->find_fix_property(
      FixMRMagnetize::MOMENT_PROPERTY, "property/atom", "vector", 3, 0, force->pair_style));

  // The own halo needs no long-range ghosts, which a local-field solve does;
  // auto takes it where the per-step ghost traffic is not paid for by an
  // evaluation every step.
  bool local = false;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k)
    local = local || fix_magnetize_[k]->local_mode();
  if (halo_mode_ == HALO_YES && local)
    MR_FAIL(lmp, "%s: halo yes cannot serve fix mr/magnetize mode local (its local field needs "
            "LIGGGHTS' ghost atoms out to the cutoff): use halo no or auto", STYLE);
  if (halo_mode_ == HALO_YES && domain->triclinic)
    MR_FAIL(lmp, "%s: halo yes needs an orthogonal box: use halo no or auto", STYLE);
  halo_ = halo_mode_ == HALO_YES ||
          (halo_mode_ == HALO_AUTO && every_ > 1 && !local && !domain->triclinic);

  // Each pair once: with newton off (required by the granular pair) the list is
  // still a newton-on one and the ghost halves come home by reverse_comm_pair.
  own_newton_ = false;
  hbuilt_ = -1;
  if (!halo_) {
    const int irequest = neighbor->request(this);
    own_newton_ = !force->newton_pair;
    if (own_newton_) neighbor->requests[irequest]->newton = 1;
  }
  set_type_radii();
}

// Per-type largest radius over all atoms now present; a type with no atom yet
// takes the largest radius of all.
void PairMRDipole::set_type_radii()
{
  const int n = atom->ntypes;
  std::vector<double> local(n + 1, 0.0);
  maxrad_.assign(n + 1, 0.0);
  const double *radius = atom->radius;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; ++i)
    if (radius[i] > local[type[i]]) local[type[i]] = radius[i];
  MPI_Allreduce(&local[0], &maxrad_[0], n + 1, MPI_DOUBLE, MPI_MAX, world);
  double all = 0.0;
  for (int t = 1; t <= n; ++t) all = maxrad_[t] > all ? maxrad_[t] : all;
  for (int t = 1; t <= n; ++t)
    if (maxrad_[t] == 0.0) maxrad_[t] = all;
  if (all == 0.0) MR_FAIL(lmp, "%s: no atoms with a radius > 0 to set the cutoff from", STYLE);
}

double PairMRDipole::max_cutoff() const
{
  double r = 0.0;
  for (size_t t = 1; t < maxrad_.size(); ++t) r = maxrad_[t] > r ? maxrad_[t] : r;
  return cutoff_factor_ * r;
}

double PairMRDipole::init_one(int i, int j)
{
  // own halo: LIGGGHTS' lists and ghost shell need reach no farther than contact
  if (halo_) return maxrad_[i] + maxrad_[j];
  return 0.5 * cutoff_factor_ * (maxrad_[i] + maxrad_[j]);
}

// The neighbor cutoff was set from the radii at init; a larger atom since
// then (insertion, growth) would miss partners.
void PairMRDipole::check_radii()
{
  const double *radius = atom->radius;
  const int *type = atom->type;
  int bad = 0;
  for (int i = 0; i < atom->nlocal; ++i)
    if (radius[i] > maxrad_[type[i]] * (1.0 + 1e-12)) bad = 1;
  int any = 0;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, world);
  if (any)
    MR_FAIL(lmp, "%s: a particle is now larger than the radius its type's cutoff was set for; "
            "start a new 'run' after inserting or growing particles", STYLE);
}

// The common direction of all moments, if there is one (every fix in mode
// external; fixes with zero field have zero moments and do not count).
bool PairMRDipole::aligned_direction(double *h) const
{
  bool have = false;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k) {
    double d[3];
    if (!fix_magnetize_[k]->aligned_moments(d)) return false;
    if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0) continue;
    if (!have) {
      h[0] = d[0], h[1] = d[1], h[2] = d[2];
      have = true;
    } else if (d[0] != h[0] || d[1] != h[1] || d[2] != h[2]) {
      return false;
    }
  }
  if (!have) h[0] = h[1] = 0.0, h[2] = 1.0;
  return true;
}

// `every k`: a full evaluation is due at the first step of a run, on every
// reneighboring (atom indices change), when any moment changed, when per-atom
// energy/virial is asked for, and k steps after the last one.
bool PairMRDipole::evaluation_due() const
{
  if (every_ <= 1 || update->setupflag || neighbor->ago == 0) return true;
  if (comm_eatom_ || comm_vatom_) return true;
  if (update->ntimestep - last_eval_ >= every_) return true;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k)
    if (fix_magnetize_[k]->moments_step() > last_eval_) return true;
  return false;
}

void PairMRDipole::compute(int eflag, int vflag)
{
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;

  if (neighbor->ago == 0) check_radii();
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  // atoms whose share is added here: all (LIGGGHTS reverse-communicates ghost
  // forces itself with newton on) or the owned ones (after our own reverse comm)
  const int nadd = (force->newton_pair && !halo_) ? nall : nlocal;

  // per-atom energy/virial this step (eflag_atom/vflag_atom are only set by ev_setup)
  comm_eatom_ = evflag && eflag_atom;
  comm_vatom_ = evflag && vflag_atom;
  if (evaluation_due()) {
    acc_.assign(6 * (size_t)(halo_ ? nlocal + 1 : nall), 0.0);
    if (own_newton_) {  // ghost entries of eatom/vatom are not cleared with newton off
      for (int i = nlocal; i < nall && comm_eatom_; ++i) eatom[i] = 0.0;
      for (int i = nlocal; i < nall && comm_vatom_; ++i)
        for (int k = 0; k < 6; ++k) vatom[i][k] = 0.0;
    }
    const double eng0 = eng_vdwl;
    double vir0[6];
    for (int k = 0; k < 6; ++k) vir0[k] = virial[k];

    double h[3];
    aligned_ = aligned_direction(h);
    if (halo_) {
      evaluate_halo(aligned_ ? h : 0);
    } else {
      evaluate(aligned_ ? h : 0);
      if (own_newton_) comm->reverse_comm_pair(this);
    }

    last_eval_ = update->ntimestep;
    if (every_ > 1) {
      saved_.assign(acc_.begin(), acc_.begin() + 6 * (size_t)nadd);
      saved_eng_ = eng_vdwl - eng0;
      for (int k = 0; k < 6; ++k) saved_virial_[k] = virial[k] - vir0[k];
    }
  } else {
    // replay the forces, torques, energy and virial of the last evaluation
    if (eflag_global) eng_vdwl += saved_eng_;
    if (vflag_global)
      for (int k = 0; k < 6; ++k) virial[k] += saved_virial_[k];
  }

  const double *a = every_ > 1 ? &saved_[0] : &acc_[0];
  double **f = atom->f;
  double **torque = atom->torque;
  for (int i = 0; i < nadd; ++i, a += 6) {
    f[i][0] += a[0], f[i][1] += a[1], f[i][2] += a[2];
    if (torque_) torque[i][0] += a[3], torque[i][1] += a[4], torque[i][2] += a[5];
  }

  // moments along their own fix's applied field (mode external): m x B_ext = 0
  if (torque_ && !aligned_) add_external_torque();
  if (vflag_fdotr) virial_fdotr_compute();
}

int PairMRDipole::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; ++i) {
    for (int k = 0; k < 6; ++k) buf[m++] = acc_[6 * i + k];
    if (comm_eatom_) buf[m++] = eatom[i];
    if (comm_vatom_)
      for (int k = 0; k < 6; ++k) buf[m++] = vatom[i][k];
  }
  return 6 + (comm_eatom_ ? 1 : 0) + (comm_vatom_ ? 6 : 0);
}

void PairMRDipole::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const int j = list[i];
    for (int k = 0; k < 6; ++k) acc_[6 * j + k] += buf[m++];
    if (comm_eatom_) eatom[j] += buf[m++];
    if (comm_vatom_)
      for (int k = 0; k < 6; ++k) vatom[j][k] += buf[m++];
  }
}

// Positions + radius and moments + nonzero flag of owned and ghost atoms, packed
// four to an atom, so the inner loops read contiguous memory; with a common
// direction h also the projections m.h (the reduced kernel's only moment input).
void PairMRDipole::pack_atoms(const double *h)
{
  double **x = atom->x;
  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  const int nall = atom->nlocal + atom->nghost;
  xs_.resize(4 * (size_t)nall);
  ms_.resize(4 * (size_t)nall);
  mh_.resize(nall);
  for (int k = 0; k < nall; ++k) {
    double *xk = &xs_[4 * k], *mk = &ms_[4 * k];
    xk[0] = x[k][0], xk[1] = x[k][1], xk[2] = x[k][2], xk[3] = radius[k];
    mk[0] = mom[k][0], mk[1] = mom[k][1], mk[2] = mom[k][2];
    mk[3] = (mom[k][0] != 0.0 || mom[k][1] != 0.0 || mom[k][2] != 0.0) ? 1.0 : 0.0;
    if (h) mh_[k] = mom[k][0] * h[0] + mom[k][1] * h[1] + mom[k][2] * h[2];
  }
  int maxj = 0;
  for (int ii = 0; ii < list->inum; ++ii)
    if (list->numneigh[list->ilist[ii]] > maxj) maxj = list->numneigh[list->ilist[ii]];
  stride_ = maxj + 8;
  batch_.resize(NBATCH * (size_t)stride_);
  bj_.resize(stride_);
}

// The partners of i (position and radius xi) inside the cutoff with a nonzero
// moment (aligned: or a zero one; branch-free: every candidate is written, the
// count advances only for real ones), gathered into the first columns of the batch: the accumulator
// row bj (the partner's index j, or with MAPPED its halo entry's row), dx dy dz
// sigma and m_j.h (ALIGNED: all moments along h, so m_j.h = 0 means m_j = 0)
// or m_j, so that the kernel loops read contiguous memory.
template <bool ALIGNED, bool MAPPED> int PairMRDipole::gather(const double *xi4, const int *jlist,
                                                             int jnum)
{
  const double *xs = &xs_[0], *ms = &ms_[0], *mh = &mh_[0];
  const int *row = MAPPED ? &hrow_[0] : 0;
  const double xi = xi4[0], yi = xi4[1], zi = xi4[2], ri = xi4[3];
  const double cutf = 0.5 * cutoff_factor_;
  double *dx = col(C_DX), *dy = col(C_DY), *dz = col(C_DZ), *sig = col(C_SIG);
  double *m0 = col(C_MX), *m1 = col(C_MY), *m2 = col(C_MZ);
  int *bj = &bj_[0];
  int n = 0;
  for (int jj = 0; jj < jnum; ++jj) {
    const int j = jlist[jj] & NEIGHMASK;
    const double *xj = xs + 4 * j;
    const double ddx = xi - xj[0], ddy = yi - xj[1], ddz = zi - xj[2];
    const double r2 = ddx * ddx + ddy * ddy + ddz * ddz;
    const double sigma = ri + xj[3];
    const double rc = cutf * sigma;
    bj[n] = MAPPED ? row[j] : j;
    dx[n] = ddx, dy[n] = ddy, dz[n] = ddz, sig[n] = sigma;
    // aligned: a partner without moment (m_j.h = 0) adds exact zeros, so it
    // needs no test; r2 > 0 drops coincident atoms (one compare, no NaN branch)
    if (ALIGNED) {
      m0[n] = mh[j];
      n += (r2 < rc * rc) & (r2 > 0.0);
    } else {
      const double *mj = ms + 4 * j;
      m0[n] = mj[0], m1[n] = mj[1], m2[n] = mj[2];
      n += (r2 < rc * rc) & (r2 > 0.0) & (mj[3] > 0.0);
    }
  }
  return n;
}

namespace {

// The kernels over one atom's gathered partners (restrict: the columns do not
// alias, so the loops vectorize; noinline: inlined into evaluate, GCC loses that).
__attribute__((noinline)) void aligned_block(
    int n, const double *__restrict__ dx, const double *__restrict__ dy,
    const double *__restrict__ dz, const double *__restrict__ sig, const double *__restrict__ muj,
    double kmi, const double *h, double *__restrict__ Fx, double *__restrict__ Fy,
    double *__restrict__ Fz, double *__restrict__ Ax, double *__restrict__ Ay,
    double *__restrict__ Az, double *__restrict__ U)
{
  const double hx = h[0], hy = h[1], hz = h[2];
  for (int k = 0; k < n; ++k) {
    const double rsq = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    MR::dipole_pair_aligned(dx[k], dy[k], dz[k], rsq, sig[k], kmi * muj[k], hx, hy, hz, Fx[k],
                            Fy[k], Fz[k], Ax[k], Ay[k], Az[k], U[k]);
  }
}

__attribute__((noinline)) void general_block(
    int n, const double *__restrict__ dx, const double *__restrict__ dy,
    const double *__restrict__ dz, const double *__restrict__ sig, const double *__restrict__ mjx,
    const double *__restrict__ mjy, const double *__restrict__ mjz, const double *mi,
    double *__restrict__ Fx, double *__restrict__ Fy, double *__restrict__ Fz,
    double *__restrict__ Tix, double *__restrict__ Tiy, double *__restrict__ Tiz,
    double *__restrict__ Tjx, double *__restrict__ Tjy, double *__restrict__ Tjz,
    double *__restrict__ U)
{
  const double mx = mi[0], my = mi[1], mz = mi[2];
  for (int k = 0; k < n; ++k) {
    const double rsq = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    MR::dipole_pair_general(dx[k], dy[k], dz[k], rsq, sig[k], mx, my, mz, mjx[k], mjy[k], mjz[k],
                            Fx[k], Fy[k], Fz[k], Tix[k], Tiy[k], Tiz[k], Tjx[k], Tjy[k], Tjz[k],
                            U[k]);
  }
}

}  // namespace

// All pairs of the list, each once, into acc_. h: the common direction of the
// moments (the reduced kernel, torques as h x sum of A), or NULL (general kernel).
void PairMRDipole::evaluate(const double *h)
{
  pack_atoms(h);
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const double *mi = &ms_[4 * i];
    if (mi[3] == 0.0) continue;
    const int *jl = list->firstneigh[i];
    const int jn = list->numneigh[i];
    const double *xi = &xs_[4 * i];
    const int n = h ? gather<true, false>(xi, jl, jn) : gather<false, false>(xi, jl, jn);
    if (n) add_batch(i, n, mi, h ? mh_[i] : 0.0, h, 1);  // the list holds each pair once
  }
  if (h) rotate_torques(h, atom->nlocal + atom->nghost);
}

// The gathered partners of i through the kernel, into the accumulators: i's row
// and the partners' rows bj (newton 1: every pair tallied whole; 0: a row
// >= nlocal takes no share, its half of energy and virial is another rank's).
void PairMRDipole::add_batch(int i, int n, const double *mi, double mhi, const double *h,
                             int newton)
{
  const int nlocal = atom->nlocal;
  const double *dx = col(C_DX), *dy = col(C_DY), *dz = col(C_DZ);
  const double *sig = col(C_SIG), *mx = col(C_MX), *my = col(C_MY), *mz = col(C_MZ);
  double *Fx = col(C_FX), *Fy = col(C_FY), *Fz = col(C_FZ), *Tix = col(C_TIX);
  double *Tiy = col(C_TIY), *Tiz = col(C_TIZ), *U = col(C_U);
  // aligned: T_i = T_j (= h x A), one set of columns serves both
  double *Tjx = h ? Tix : col(C_TJX), *Tjy = h ? Tiy : col(C_TJY), *Tjz = h ? Tiz : col(C_TJZ);
  const int *bj = &bj_[0];
  double *acc = &acc_[0];
  if (h)
    aligned_block(n, dx, dy, dz, sig, mx, MR::MU0_OVER_4PI * mhi, h, Fx, Fy, Fz, Tix, Tiy, Tiz,
                  U);
  else
    general_block(n, dx, dy, dz, sig, mx, my, mz, mi, Fx, Fy, Fz, Tix, Tiy, Tiz, Tjx, Tjy, Tjz,
                  U);
  double ai[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k < n; ++k) {
    double *aj = acc + 6 * bj[k];
    ai[0] += Fx[k], ai[1] += Fy[k], ai[2] += Fz[k];
    ai[3] += Tix[k], ai[4] += Tiy[k], ai[5] += Tiz[k];
    aj[0] -= Fx[k], aj[1] -= Fy[k], aj[2] -= Fz[k];
    aj[3] += Tjx[k], aj[4] += Tjy[k], aj[5] += Tjz[k];
  }
  for (int c = 0; c < 6; ++c) acc[6 * i + c] += ai[c];
  if (evflag)
    for (int k = 0; k < n; ++k)
      ev_tally_xyz(i, bj[k], nlocal, newton, U[k], 0.0, Fx[k], Fy[k], Fz[k], dx[k], dy[k], dz[k]);
}

// aligned kernel: the torque columns summed A; the torque is h x A
void PairMRDipole::rotate_torques(const double *h, int nrows)
{
  double *acc = &acc_[0];
  for (int i = 0; i < nrows; ++i) {
    double *ai = acc + 6 * i, t[3];
    MR::cross3(h, ai + 3, t);
    ai[3] = t[0], ai[4] = t[1], ai[5] = t[2];
  }
}

// Own halo (keyword halo): every rank receives the moments and positions of all
// magnetic atoms and keeps the periodic images that can reach its subdomain,
// with a list of partners per owned atom (within cutoff + skin) built when
// LIGGGHTS reneighbors or an atom has moved skin/2. A pair is listed once where
// both atoms are owned here (by the lower global index; an atom and its own
// image by the image's sign) and on both ranks where they are not, each
// keeping its own atom's share.
void PairMRDipole::gather_all()
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  sent_local_.clear();
  sendbuf_.clear();
  for (int i = 0; i < nlocal; ++i) {
    if (mom[i][0] == 0.0 && mom[i][1] == 0.0 && mom[i][2] == 0.0) continue;
    sent_local_.push_back(i);
    const double v[HREC] = {x[i][0],   x[i][1],   x[i][2],   radius[i],
                            mom[i][0], mom[i][1], mom[i][2], (double)atom->tag[i],
                            (double)atom->type[i], (double)atom->mask[i],
                            atom->molecule ? (double)atom->molecule[i] : -1.0};
    sendbuf_.insert(sendbuf_.end(), v, v + HREC);
  }
  const int nprocs = comm->nprocs, me = comm->me;
  int nsend = (int)sent_local_.size();
  counts_.resize(nprocs);
  displs_.resize(nprocs);
  MPI_Allgather(&nsend, 1, MPI_INT, &counts_[0], 1, MPI_INT, world);
  std::vector<int> cr(nprocs), dr(nprocs);
  ntotal_ = 0;
  for (int p = 0; p < nprocs; ++p) {
    displs_[p] = ntotal_, dr[p] = HREC * ntotal_, cr[p] = HREC * counts_[p];
    ntotal_ += counts_[p];
  }
  recvbuf_.resize(HREC * (size_t)ntotal_ + 1);
  MPI_Allgatherv(nsend ? &sendbuf_[0] : 0, HREC * nsend, MPI_DOUBLE, &recvbuf_[0], &cr[0],
                 &dr[0], MPI_DOUBLE, world);
  gidx_.assign(nlocal, -1);
  for (int p = 0; p < nsend; ++p) gidx_[sent_local_[p]] = displs_[me] + p;
}

// The halo list is still valid: no reneighboring since it was built, the same
// atoms in the same order, none moved skin/2 (every rank sees the same data,
// so all decide alike).
bool PairMRDipole::halo_list_valid() const
{
  if (hbuilt_ < 0 || neighbor->lastcall > hbuilt_ || ntotal_ != (int)hx0_.size() / 4) return false;
  const double lim = 0.25 * neighbor->skin * neighbor->skin;
  for (int g = 0; g < ntotal_; ++g) {
    const double *r = &recvbuf_[HREC * (size_t)g], *r0 = &hx0_[4 * (size_t)g];
    if (r[7] != r0[3]) return false;
    const double dx = r[0] - r0[0], dy = r[1] - r0[1], dz = r[2] - r0[2];
    if (dx * dx + dy * dy + dz * dz > lim) return false;
  }
  return true;
}

// The periodic images of the gathered atoms within reach of this subdomain,
// and each owned atom's partners among them.
void PairMRDipole::build_halo_list(const double *h)
{
  const int nlocal = atom->nlocal, me = comm->me;
  // region: the subdomain and the owned atoms (which may have left it since
  // reneighboring), widened by the cutoff and the skin; images: every shift
  // that can bring a gathered atom into it
  const double rc = max_cutoff(), skin = neighbor->skin;
  const double pad = rc + skin;
  double **x = atom->x;
  int nimg[3], nbin[3], base = 1;
  double lo[3], hi[3], prd[3], binv[3];
  for (int d = 0; d < 3; ++d) {
    lo[d] = domain->sublo[d], hi[d] = domain->subhi[d];
    for (int i = 0; i < nlocal; ++i) {
      lo[d] = x[i][d] < lo[d] ? x[i][d] : lo[d];
      hi[d] = x[i][d] > hi[d] ? x[i][d] : hi[d];
    }
    lo[d] -= pad, hi[d] += pad;
    prd[d] = domain->prd[d];
    nimg[d] = 0;
    if (domain->periodicity[d] && ntotal_ > 0) {
      double gmin = recvbuf_[d], gmax = recvbuf_[d];
      for (int g = 1; g < ntotal_; ++g) {
        const double v = recvbuf_[HREC * (size_t)g + d];
        gmin = v < gmin ? v : gmin, gmax = v > gmax ? v : gmax;
      }
      const int smin = (int)std::floor((lo[d] - gmax) / prd[d]);
      const int smax = (int)std::ceil((hi[d] - gmin) / prd[d]);
      nimg[d] = -smin > smax ? -smin : smax;
    }
    if (2 * nimg[d] + 1 > base) base = 2 * nimg[d] + 1;
    // bins >= (rc + skin)/2: the partners of an atom lie within two bins of its own
    nbin[d] = (int)((hi[d] - lo[d]) / (0.5 * (rc + skin)));
    if (nbin[d] < 1) nbin[d] = 1;
    binv[d] = nbin[d] / (hi[d] - lo[d]);
  }
  struct Bin {
    int n[3];
    double lo[3], inv[3];
    int of(const double *p, int *b) const {
      for (int d = 0; d < 3; ++d) {
        b[d] = (int)((p[d] - lo[d]) * inv[d]);
        b[d] = b[d] < 0 ? 0 : (b[d] >= n[d] ? n[d] - 1 : b[d]);
      }
      return (b[2] * n[1] + b[1]) * n[0] + b[0];
    }
  } bins;
  for (int d = 0; d < 3; ++d) bins.n[d] = nbin[d], bins.lo[d] = lo[d], bins.inv[d] = binv[d];
  const int nbins = nbin[0] * nbin[1] * nbin[2];

  hg_.clear(), hshift_.clear();
  std::vector<int> ebin, hcode;  // image code: antisymmetric in the shift
  for (int g = 0; g < ntotal_; ++g) {
    const double *r = &recvbuf_[HREC * (size_t)g];
    for (int sx = -nimg[0]; sx <= nimg[0]; ++sx)
      for (int sy = -nimg[1]; sy <= nimg[1]; ++sy)
        for (int sz = -nimg[2]; sz <= nimg[2]; ++sz) {
          const double s[3] = {sx * prd[0], sy * prd[1], sz * prd[2]};
          const double p[3] = {r[0] + s[0], r[1] + s[1], r[2] + s[2]};
          if (p[0] < lo[0] || p[0] >= hi[0] || p[1] < lo[1] || p[1] >= hi[1] || p[2] < lo[2] ||
              p[2] >= hi[2])
            continue;
          int b[3];
          hg_.push_back(g);
          hshift_.insert(hshift_.end(), s, s + 3);
          hcode.push_back((sx * base + sy) * base + sz);
          ebin.push_back(bins.of(p, b));
        }
  }
  const int nh = (int)hg_.size();
  const int mine0 = displs_[me], mine1 = displs_[me] + counts_[me];
  hrow_.resize(nh);
  for (int e = 0; e < nh; ++e)
    hrow_[e] = (hg_[e] >= mine0 && hg_[e] < mine1) ? sent_local_[hg_[e] - mine0] : nlocal;
  update_halo(h);

  // entries sorted by bin
  std::vector<int> start(nbins + 1, 0), order(nh);
  for (int e = 0; e < nh; ++e) ++start[ebin[e] + 1];
  for (int c = 0; c < nbins; ++c) start[c + 1] += start[c];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int e = 0; e < nh; ++e) order[fill[ebin[e]]++] = e;

  const double *radius = atom->radius;
  const double cutf = 0.5 * cutoff_factor_;
  const double *xs = &xs_[0];
  hfirst_.assign(nlocal + 1, 0);
  hlist_.clear();
  int maxn = 0;
  for (int i = 0; i < nlocal; ++i) {
    hfirst_[i] = (int)hlist_.size();
    const int gi = gidx_[i];
    if (gi >= 0) {
      int b[3];
      bins.of(x[i], b);
      for (int z = b[2] - 2; z <= b[2] + 2; ++z)
        for (int y = b[1] - 2; y <= b[1] + 2; ++y) {
          if (z < 0 || z >= nbin[2] || y < 0 || y >= nbin[1]) continue;
          const int row = (z * nbin[1] + y) * nbin[0];
          const int x0 = b[0] - 2 < 0 ? 0 : b[0] - 2;
          const int x1 = b[0] + 2 >= nbin[0] ? nbin[0] - 1 : b[0] + 2;
          for (int k = start[row + x0]; k < start[row + x1 + 1]; ++k) {
            const int e = order[k];
            const double *xj = xs + 4 * e;
            const double dx = x[i][0] - xj[0], dy = x[i][1] - xj[1], dz = x[i][2] - xj[2];
            const double rl = cutf * (radius[i] + xj[3]) + skin;
            const bool keep =
                hrow_[e] == nlocal || hg_[e] > gi || (hg_[e] == gi && hcode[e] > 0);
            if (keep && dx * dx + dy * dy + dz * dz < rl * rl && interacts(i, hg_[e]))
              hlist_.push_back(e);
          }
        }
    }
    const int n = (int)hlist_.size() - hfirst_[i];
    maxn = n > maxn ? n : maxn;
  }
  hfirst_[nlocal] = (int)hlist_.size();
  stride_ = maxn + 8;
  batch_.resize(NBATCH * (size_t)stride_);
  bj_.resize(stride_);

  hx0_.resize(4 * (size_t)ntotal_);
  for (int g = 0; g < ntotal_; ++g) {
    const double *r = &recvbuf_[HREC * (size_t)g];
    double *r0 = &hx0_[4 * (size_t)g];
    r0[0] = r[0], r0[1] = r[1], r0[2] = r[2], r0[3] = r[7];
  }
  hbuilt_ = update->ntimestep;
}

// Owned atom i and gathered atom g are partners for this pair style: the type
// pair is ours (pair_coeff, under hybrid) and neigh_modify exclude keeps it, as
// in the neighbor lists LIGGGHTS builds for the ghost path.
bool PairMRDipole::interacts(int i, int g) const
{
  const double *r = &recvbuf_[HREC * (size_t)g];
  const int it = atom->type[i], jt = (int)r[8];
  if (!setflag[it < jt ? it : jt][it < jt ? jt : it]) return false;
  return !MR::excluded_pair(neighbor, it, jt, atom->mask[i], (int)r[9],
                            atom->molecule ? atom->molecule[i] : -1, (int)r[10]);
}

// Positions, radii and moments of the halo entries from this step's gathering,
// packed like pack_atoms packs atoms (h: also m.h).
void PairMRDipole::update_halo(const double *h)
{
  const int nh = (int)hg_.size();
  xs_.resize(4 * (size_t)nh + 4);
  ms_.resize(4 * (size_t)nh + 4);
  mh_.resize(nh + 1);
  for (int e = 0; e < nh; ++e) {
    const double *r = &recvbuf_[HREC * (size_t)hg_[e]], *s = &hshift_[3 * (size_t)e];
    double *xe = &xs_[4 * e], *me = &ms_[4 * e];
    xe[0] = r[0] + s[0], xe[1] = r[1] + s[1], xe[2] = r[2] + s[2], xe[3] = r[3];
    me[0] = r[4], me[1] = r[5], me[2] = r[6], me[3] = 1.0;
    if (h) mh_[e] = r[4] * h[0] + r[5] * h[1] + r[6] * h[2];
  }
}

// evaluate() with the own halo: rows 0..nlocal-1 of acc_ are the owned atoms,
// row nlocal takes the shares of other ranks' atoms (dropped).
void PairMRDipole::evaluate_halo(const double *h)
{
  gather_all();
  if (halo_list_valid()) update_halo(h);
  else build_halo_list(h);
  double **x = atom->x;
  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (gidx_[i] < 0) continue;  // no moment
    const double xi[4] = {x[i][0], x[i][1], x[i][2], radius[i]};
    const int *jl = hlist_.data() + hfirst_[i];
    const int jn = hfirst_[i + 1] - hfirst_[i];
    const double mhi = h ? mom[i][0] * h[0] + mom[i][1] * h[1] + mom[i][2] * h[2] : 0.0;
    const int n = h ? gather<true, true>(xi, jl, jn) : gather<false, true>(xi, jl, jn);
    if (n) add_batch(i, n, mom[i], mhi, h, 0);
  }
  if (h) rotate_torques(h, atom->nlocal);
}

// m x mu0 H_ext of each fix's atoms; zero in mode external, where m is along H_ext.
void PairMRDipole::add_external_torque()
{
  double **torque = atom->torque;
  double **mom = fix_moment_->array_atom;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k) {
    const double *H = fix_magnetize_[k]->applied_field();
    const double B[3] = {MR::MU0 * H[0], MR::MU0 * H[1], MR::MU0 * H[2]};
    const int bit = fix_magnetize_[k]->groupbit;
    for (int i = 0; i < nlocal; ++i) {
      if (!(mask[i] & bit)) continue;
      double t[3];
      MR::cross3(mom[i], B, t);
      torque[i][0] += t[0];
      torque[i][1] += t[1];
      torque[i][2] += t[2];
    }
  }
}

void PairMRDipole::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  const int n = atom->ntypes;
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) fwrite(&setflag[i][j], sizeof(int), 1, fp);
}

void PairMRDipole::read_restart(FILE *fp, const int major, const int minor)
{
  read_restart_settings(fp, major, minor);
  allocate();
  const int n = atom->ntypes;
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) {
      if (comm->me == 0) {
        if (fread(&setflag[i][j], sizeof(int), 1, fp) != 1)
          error->one(FLERR, "Pair mr/dipole: truncated restart file");
      }
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
    }
}

void PairMRDipole::write_restart_settings(FILE *fp)
{
  const int t = torque_ ? 1 : 0;
  fwrite(&cutoff_factor_, sizeof(double), 1, fp);
  fwrite(&t, sizeof(int), 1, fp);
  fwrite(&every_, sizeof(int), 1, fp);
  fwrite(&halo_mode_, sizeof(int), 1, fp);
}

void PairMRDipole::read_restart_settings(FILE *fp, const int, const int)
{
  int t = 1;
  if (comm->me == 0) {
    if (fread(&cutoff_factor_, sizeof(double), 1, fp) != 1 || fread(&t, sizeof(int), 1, fp) != 1 ||
        fread(&every_, sizeof(int), 1, fp) != 1 || fread(&halo_mode_, sizeof(int), 1, fp) != 1)
      error->one(FLERR, "Pair mr/dipole: truncated restart file");
  }
  MPI_Bcast(&cutoff_factor_, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&t, 1, MPI_INT, 0, world);
  MPI_Bcast(&every_, 1, MPI_INT, 0, world);
  MPI_Bcast(&halo_mode_, 1, MPI_INT, 0, world);
  torque_ = t != 0;
}
