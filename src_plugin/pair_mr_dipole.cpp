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

#include "fix_mr_magnetize.h"
#include "mr_args.h"
#include "mr_dipole.h"
#include "mr_magnetization.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/dipole";
}

PairMRDipole::PairMRDipole(LAMMPS *lmp)
    : Pair(lmp), cutoff_factor_(6.0), torque_(true), fix_moment_(0)
{
  single_enable = 0;
  restartinfo = 1;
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
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s' (cutoff_factor, torque)", STYLE, kw);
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

  neighbor->request(this);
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

void PairMRDipole::compute(int eflag, int vflag)
{
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;

  if (neighbor->ago == 0) check_radii();

  double **x = atom->x;
  double **f = atom->f;
  double **torque = atom->torque;
  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const double cutf = 0.5 * cutoff_factor_;
  const bool do_torque = torque_;

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // Per atom i: a branch-free pass gathers the partners inside the cutoff
  // (structure of arrays), MR::dipole_pair_batch evaluates them in one
  // vectorizable loop, a third pass scatters. Positions, radii and moments of
  // owned and ghost atoms are first copied to contiguous arrays.
  const int nall = nlocal + atom->nghost;
  static std::vector<double> xr, mr;
  static std::vector<double> buf;
  static std::vector<int> bidx;
  if ((int)xr.size() < 4 * nall) {
    xr.resize(4 * nall + 400);
    mr.resize(4 * nall + 400);
  }
  double *const xs = &xr[0];
  double *const ms = &mr[0];
  for (int k = 0; k < nall; ++k) {
    xs[4 * k] = x[k][0];
    xs[4 * k + 1] = x[k][1];
    xs[4 * k + 2] = x[k][2];
    xs[4 * k + 3] = radius[k];
    ms[4 * k] = mom[k][0];
    ms[4 * k + 1] = mom[k][1];
    ms[4 * k + 2] = mom[k][2];
    ms[4 * k + 3] = (mom[k][0] != 0.0 || mom[k][1] != 0.0 || mom[k][2] != 0.0) ? 1.0 : 0.0;
  }
  int maxj = 0;
  for (int ii = 0; ii < inum; ++ii)
    if (numneigh[ilist[ii]] > maxj) maxj = numneigh[ilist[ii]];
  const int stride = maxj + 8;
  if ((int)buf.size() < 17 * stride) buf.resize(17 * stride);
  if ((int)bidx.size() < stride) bidx.resize(stride);
  double *const bdx = &buf[0], *const bdy = bdx + stride, *const bdz = bdy + stride;
  double *const brsq = bdz + stride, *const bsig = brsq + stride;
  double *const bmx = bsig + stride, *const bmy = bmx + stride, *const bmz = bmy + stride;
  double *const Fx = bmz + stride, *const Fy = Fx + stride, *const Fz = Fy + stride;
  double *const Tix = Fz + stride, *const Tiy = Tix + stride, *const Tiz = Tiy + stride;
  double *const Tjx = Tiz + stride, *const Tjy = Tjx + stride, *const Tjz = Tjy + stride;
  double *const U = Fx;  // energy reuses a slot below only when evflag (see scatter)
  static std::vector<double> ubuf;
  if ((int)ubuf.size() < stride) ubuf.resize(stride);
  double *const Ub = &ubuf[0];
  (void)U;
  int *const bj = &bidx[0];

  for (int ii = 0; ii < inum; ++ii) {
    const int i = ilist[ii];
    const double *mi = ms + 4 * i;
    if (mi[3] == 0.0) continue;
    const double xi = xs[4 * i], yi = xs[4 * i + 1], zi = xs[4 * i + 2], ri = xs[4 * i + 3];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];

    int n = 0;
    for (int jj = 0; jj < jnum; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *xj = xs + 4 * j;
      const double dx = xi - xj[0], dy = yi - xj[1], dz = zi - xj[2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double sigma = ri + xj[3];
      const double rc = cutf * sigma;
      const double *mj = ms + 4 * j;
      bj[n] = j;
      bdx[n] = dx;
      bdy[n] = dy;
      bdz[n] = dz;
      brsq[n] = rsq;
      bsig[n] = sigma;
      bmx[n] = mj[0];
      bmy[n] = mj[1];
      bmz[n] = mj[2];
      n += (rsq < rc * rc) & (rsq != 0.0) & (mj[3] != 0.0);
    }
    if (n == 0) continue;
    MR::dipole_pair_batch(n, bdx, bdy, bdz, brsq, bsig, bmx, bmy, bmz, mi, Fx, Fy, Fz, Tix, Tiy,
                          Tiz, Tjx, Tjy, Tjz, Ub);

    double fix = 0.0, fiy = 0.0, fiz = 0.0, tix = 0.0, tiy = 0.0, tiz = 0.0;
    for (int k = 0; k < n; ++k) {
      const int j = bj[k];
      fix += Fx[k];
      fiy += Fy[k];
      fiz += Fz[k];
      const bool jown = newton_pair || j < nlocal;
      if (jown) {
        f[j][0] -= Fx[k];
        f[j][1] -= Fy[k];
        f[j][2] -= Fz[k];
      }
      if (do_torque) {
        tix += Tix[k];
        tiy += Tiy[k];
        tiz += Tiz[k];
        if (jown) {
          torque[j][0] += Tjx[k];
          torque[j][1] += Tjy[k];
          torque[j][2] += Tjz[k];
        }
      }
      if (evflag)
        ev_tally_xyz(i, j, nlocal, newton_pair, Ub[k], 0.0, Fx[k], Fy[k], Fz[k], bdx[k], bdy[k],
                     bdz[k]);
    }
    f[i][0] += fix;
    f[i][1] += fiy;
    f[i][2] += fiz;
    if (do_torque) {
      torque[i][0] += tix;
      torque[i][1] += tiy;
      torque[i][2] += tiz;
    }
  }

  if (do_torque) add_external_torque();
  if (vflag_fdotr) virial_fdotr_compute();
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
}

void PairMRDipole::read_restart_settings(FILE *fp, const int, const int)
{
  int t = 1;
  if (comm->me == 0) {
    if (fread(&cutoff_factor_, sizeof(double), 1, fp) != 1 || fread(&t, sizeof(int), 1, fp) != 1)
      error->one(FLERR, "Pair mr/dipole: truncated restart file");
  }
  MPI_Bcast(&cutoff_factor_, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&t, 1, MPI_INT, 0, world);
  torque_ = t != 0;
}
