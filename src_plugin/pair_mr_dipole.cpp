#include "pair_mr_dipole.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "atom.h"
#include "comm.h"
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

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/dipole";
}

PairMRDipole::PairMRDipole(LAMMPS *lmp)
    : Pair(lmp), cutoff_factor_(6.0), torque_(true), every_(1), last_eval_(-1), saved_eng_(0.0),
      fix_moment_(0), stride_(0), own_newton_(false), aligned_(false), comm_eatom_(false),
      comm_vatom_(false)
{
  single_enable = 0;
  restartinfo = 1;
  comm_reverse = comm_reverse_off = 13;  // force, torque, and per-atom energy/virial
  one_coeff = 1;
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
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s' (cutoff_factor, torque, every)", STYLE, kw);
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

  // Each pair once: with newton off (required by the granular pair) the list is
  // still a newton-on one and the ghost halves come home by reverse_comm_pair.
  const int irequest = neighbor->request(this);
  own_newton_ = !force->newton_pair;
  if (own_newton_) neighbor->requests[irequest]->newton = 1;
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
  const int nadd = force->newton_pair ? nall : nlocal;

  // per-atom energy/virial this step (eflag_atom/vflag_atom are only set by ev_setup)
  comm_eatom_ = evflag && eflag_atom;
  comm_vatom_ = evflag && vflag_atom;
  if (evaluation_due()) {
    acc_.assign(6 * (size_t)nall, 0.0);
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
    evaluate(aligned_ ? h : 0);
    if (own_newton_) comm->reverse_comm_pair(this);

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

// The partners of i inside the cutoff with a nonzero moment (branch-free: every
// candidate is written, the count advances only for real ones), gathered into
// the first columns of the batch: bj, dx dy dz sigma and m_j.h (ALIGNED: all
// moments along h, so m_j.h = 0 means m_j = 0) or m_j, so that the kernel loops
// read contiguous memory.
template <bool ALIGNED> int PairMRDipole::gather(int i)
{
  const double *xs = &xs_[0], *ms = &ms_[0], *mh = &mh_[0];
  const double xi = xs[4 * i], yi = xs[4 * i + 1], zi = xs[4 * i + 2], ri = xs[4 * i + 3];
  const double cutf = 0.5 * cutoff_factor_;
  const int *jlist = list->firstneigh[i];
  const int jnum = list->numneigh[i];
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
    bj[n] = j;
    dx[n] = ddx, dy[n] = ddy, dz[n] = ddz, sig[n] = sigma;
    bool magnetic;
    if (ALIGNED) {
      m0[n] = mh[j];
      magnetic = mh[j] != 0.0;
    } else {
      const double *mj = ms + 4 * j;
      m0[n] = mj[0], m1[n] = mj[1], m2[n] = mj[2];
      magnetic = mj[3] != 0.0;
    }
    n += (r2 < rc * rc) & (r2 != 0.0) & magnetic;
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
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton = 1;  // the list holds each pair once (see init_style)
  const double *dx = col(C_DX), *dy = col(C_DY), *dz = col(C_DZ);
  const double *sig = col(C_SIG), *mx = col(C_MX), *my = col(C_MY), *mz = col(C_MZ);
  double *Fx = col(C_FX), *Fy = col(C_FY), *Fz = col(C_FZ), *Tix = col(C_TIX);
  double *Tiy = col(C_TIY), *Tiz = col(C_TIZ), *U = col(C_U);
  // aligned: T_i = T_j (= h x A), one set of columns serves both
  double *Tjx = h ? Tix : col(C_TJX), *Tjy = h ? Tiy : col(C_TJY), *Tjz = h ? Tiz : col(C_TJZ);
  const int *bj = &bj_[0];
  double *acc = &acc_[0];

  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const double *mi = &ms_[4 * i];
    if (mi[3] == 0.0) continue;
    const int n = h ? gather<true>(i) : gather<false>(i);
    if (n == 0) continue;
    if (h)
      aligned_block(n, dx, dy, dz, sig, mx, MR::MU0_OVER_4PI * mh_[i], h, Fx, Fy, Fz, Tix,
                    Tiy, Tiz, U);
    else
      general_block(n, dx, dy, dz, sig, mx, my, mz, mi, Fx, Fy, Fz, Tix, Tiy, Tiz, Tjx, Tjy,
                    Tjz, U);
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
        ev_tally_xyz(i, bj[k], nlocal, newton, U[k], 0.0, Fx[k], Fy[k], Fz[k], dx[k], dy[k],
                     dz[k]);
  }
  if (!h) return;
  for (int i = 0; i < nall; ++i) {
    double *ai = acc + 6 * i, t[3];
    MR::cross3(h, ai + 3, t);
    ai[3] = t[0], ai[4] = t[1], ai[5] = t[2];
  }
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
}

void PairMRDipole::read_restart_settings(FILE *fp, const int, const int)
{
  int t = 1;
  if (comm->me == 0) {
    if (fread(&cutoff_factor_, sizeof(double), 1, fp) != 1 || fread(&t, sizeof(int), 1, fp) != 1 ||
        fread(&every_, sizeof(int), 1, fp) != 1)
      error->one(FLERR, "Pair mr/dipole: truncated restart file");
  }
  MPI_Bcast(&cutoff_factor_, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&t, 1, MPI_INT, 0, world);
  MPI_Bcast(&every_, 1, MPI_INT, 0, world);
  torque_ = t != 0;
}
