#include "pair_mr_lubrication.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include "mr_args.h"
#include "mr_pair_tables.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/lubrication";
}

PairMRLubrication::PairMRLubrication(LAMMPS *lmp) : Pair(lmp), viscosity_set_(false)
{
  s_.eta = 0.0;
  s_.g_max = 0.5;
  s_.g_min = 1e-3;
  s_.tangential = true;
  s_.rotation = true;
  single_enable = 0;
  restartinfo = 0;
  one_coeff = 1;
  // tallied per pair (ev_tally_xyz): the forces are not central
  no_virial_fdotr_compute = 1;
}

PairMRLubrication::~PairMRLubrication()
{
  MR::free_pair_tables(lmp, this);
}

void PairMRLubrication::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "viscosity") == 0) {
      s_.eta = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(s_.eta > 0.0)) MR_FAIL(lmp, "%s: viscosity must be > 0, got %g", STYLE, s_.eta);
      viscosity_set_ = true;
      iarg += 2;
    } else if (strcmp(kw, "cutoff_gap") == 0) {
      s_.g_max = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else if (strcmp(kw, "min_gap") == 0) {
      s_.g_min = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(s_.g_min > 0.0))
        MR_FAIL(lmp, "%s: min_gap must be > 0 (the resistance diverges at contact), got %g",
                STYLE, s_.g_min);
      iarg += 2;
    } else if (strcmp(kw, "tangential") == 0) {
      s_.tangential = MR::parse_yes_no(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else if (strcmp(kw, "rotation") == 0) {
      s_.rotation = MR::parse_yes_no(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s' (viscosity, cutoff_gap, min_gap, tangential, "
              "rotation)", STYLE, kw);
    }
  }
  if (!viscosity_set_) MR_FAIL(lmp, "%s: keyword 'viscosity' is required", STYLE);
  if (!(s_.g_max > s_.g_min))
    MR_FAIL(lmp, "%s: cutoff_gap must be > min_gap, got cutoff_gap %g, min_gap %g", STYLE,
            s_.g_max, s_.g_min);
}

void PairMRLubrication::coeff(int narg, char **arg)
{
  if (narg != 2)
    MR_FAIL(lmp, "%s: pair_coeff takes no parameters ('pair_coeff I J'), got %d extra ('%s'%s)",
            STYLE, narg - 2, narg > 2 ? arg[2] : "", narg > 3 ? " ..." : "");
  MR::set_coeff_pairs(lmp, this, arg);
}

void PairMRLubrication::init_style()
{
  MR::require_si_units(lmp, "pair_style mr/lubrication");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    MR_FAIL(lmp, "%s requires per-atom radius, rmass, omega and torque "
            "(atom_style sphere or granular)", STYLE);
  if (!comm->ghost_velocity)
    MR_FAIL(lmp, "%s needs the velocities of ghost atoms: add 'communicate single vel yes'",
            STYLE);
  neighbor->request(this);
  set_type_properties();
  check_stability();
  widen_ghost_shell();
  set_type_prefactors();
}

// LIGGGHTS' granular communication sends as ghosts only the atoms j within
// cutghost/2 + skin/2 + r_j of a subdomain face (Comm::decide; see
// FixMRMagnetize::extend_cut_ghost), and a partner of an owned atom must be a ghost out
// to the pair cutoff rc(i,j) plus the skin: cutghost >= 2 (rc(i,j) - r_j) + skin for the
// smallest r_j of each type. Raised to that (comm->cutghostuser) where the default
// (the largest neighbor cutoff) falls short; never lowered.
void PairMRLubrication::widen_ghost_shell()
{
  const int n = atom->ntypes;
  double need = 0.0;
  for (int j = 1; j <= n; ++j) {
    if (minrad_[j] <= 0.0) continue;  // no atoms of this type
    for (int i = 1; i <= n; ++i) {
      const double c = 2.0 * (init_one(i, j) - minrad_[j]) + neighbor->skin;
      need = c > need ? c : need;
    }
  }
  if (comm->cutghostuser < need) comm->cutghostuser = need;
}

// Per type over the atoms now present: largest radius (cutoff), smallest radius (ghost
// shell), smallest mass and moment of inertia (stability). A type without atoms takes
// the largest radius for its cutoff.
void PairMRLubrication::set_type_properties()
{
  const int n = atom->ntypes;
  const double BIG = 1e300;
  std::vector<double> r(n + 1, 0.0), rmin(n + 1, BIG), m(n + 1, BIG), I(n + 1, BIG);
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; ++i) {
    const int t = type[i];
    if (radius[i] > r[t]) r[t] = radius[i];
    if (radius[i] < rmin[t]) rmin[t] = radius[i];
    if (rmass[i] < m[t]) m[t] = rmass[i];
    const double Ii = 0.4 * rmass[i] * radius[i] * radius[i];
    if (Ii < I[t]) I[t] = Ii;
  }
  maxrad_.assign(n + 1, 0.0);
  minmass_.assign(n + 1, BIG);
  mininertia_.assign(n + 1, BIG);
  minrad_.assign(n + 1, BIG);
  MPI_Allreduce(&r[0], &maxrad_[0], n + 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&rmin[0], &minrad_[0], n + 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&m[0], &minmass_[0], n + 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&I[0], &mininertia_[0], n + 1, MPI_DOUBLE, MPI_MIN, world);
  double all = 0.0;
  for (int t = 1; t <= n; ++t) all = maxrad_[t] > all ? maxrad_[t] : all;
  if (all == 0.0) MR_FAIL(lmp, "%s: no atoms with a radius > 0 to set the cutoff from", STYLE);
  for (int t = 1; t <= n; ++t) {
    if (maxrad_[t] == 0.0) maxrad_[t] = all;
    if (minrad_[t] >= BIG) minrad_[t] = 0.0;  // no atoms of this type
  }
}

// Explicit update of a resistance c: stable for rate * dt <= 1 (mr_lubrication.h). The
// worst pair of each pair of types: largest radii (largest c), smallest masses.
void PairMRLubrication::check_stability()
{
  const int n = atom->ntypes;
  const double dt = update->dt;
  double worst = 0.0, gmin_needed = 0.0;
  int ti = 0, tj = 0;
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) {
      if (!setflag[i][j] || minmass_[i] >= 1e300 || minmass_[j] >= 1e300) continue;
      MR::LubricationCoeffs c;
      MR::lubrication_coeffs(s_, maxrad_[i], maxrad_[j], s_.g_min, c);
      const double rate = MR::lubrication_rate(c, minmass_[i], minmass_[j], mininertia_[i],
                                               mininertia_[j]);
      if (rate > worst) {
        worst = rate, ti = i, tj = j;
        gmin_needed = MR::smallest_stable_gmin(s_, maxrad_[i], maxrad_[j], minmass_[i],
                                               minmass_[j], mininertia_[i], mininertia_[j], dt);
      }
    }
  if (worst * dt > 1.0) {
    if (gmin_needed >= s_.g_max)
      MR_FAIL(lmp, "%s: time step %g s exceeds the largest stable one, %g s (explicit "
              "resistance at min_gap %g, types %d %d, relaxation rate %g 1/s); no min_gap below "
              "cutoff_gap %g is stable at this time step: use timestep <= %g", STYLE, dt,
              1.0 / worst, s_.g_min, ti, tj, worst, s_.g_max, 1.0 / worst);
    MR_FAIL(lmp, "%s: time step %g s exceeds the largest stable one, %g s (explicit resistance "
            "at min_gap %g, types %d %d, relaxation rate %g 1/s): use timestep <= %g or "
            "min_gap >= %.4g (the smallest allowed at this time step)", STYLE, dt, 1.0 / worst,
            s_.g_min, ti, tj, worst, 1.0 / worst, gmin_needed);
  }
}

double PairMRLubrication::init_one(int i, int j)
{
  return (maxrad_[i] + maxrad_[j]) * (1.0 + 0.5 * s_.g_max);
}


// Prefactors of each pair of types whose atoms all have one radius (the usual case: no
// recomputation when a list mixes MR and wall spheres); trad_[t] is that radius, or -1.
void PairMRLubrication::set_type_prefactors()
{
  const int n = atom->ntypes;
  trad_.assign(n + 1, -1.0);
  for (int t = 1; t <= n; ++t)
    if (minrad_[t] > 0.0 && minrad_[t] == maxrad_[t]) trad_[t] = maxrad_[t];
  ptab_.assign((n + 1) * (n + 1), MR::LubricationPrefactors());
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (trad_[i] > 0.0 && trad_[j] > 0.0)
        MR::lubrication_prefactors(s_, trad_[i], trad_[j], ptab_[i * (n + 1) + j]);
}

// Per atom i, three passes over its neighbours: (1) the squared-distance test, without a
// branch, collecting the partners in range (about half of the list entries: a branch
// there is mispredicted half the time); (2) 1/r, 1/xe and ln(1/xe) of those, independent
// iterations whose sqrt, divisions and log overlap; (3) the coefficients, forces, torques.
// Measured on the shear cell: doc/pair_mr_lubrication.md, "Cost".
void PairMRLubrication::compute(int eflag, int vflag)
{
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  if (neighbor->ago == 0) MR::check_radii_not_grown(lmp, STYLE, maxrad_);

  double **x = atom->x, **v = atom->v, **f = atom->f;
  double **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const double gcut = 1.0 + 0.5 * s_.g_max, g_min = s_.g_min;
  const int nt1 = atom->ntypes + 1;
  const double *trad = &trad_[0];
  // no energy; the global virial is summed here (as ev_tally_xyz would), the per-atom one
  // goes through ev_tally_xyz
  const bool vatom = evflag && vflag_atom, vglobal = evflag && vflag_global && !vatom;
  double vir[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

  // prefactors of the last pair of radii outside the type table: recomputed when they change
  double ai_c = -1.0, aj_c = -1.0;
  MR::LubricationPrefactors pc = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    if (static_cast<int>(bj_.size()) < jnum) {
      bj_.resize(jnum), brsq_.resize(jnum), binv_r_.resize(jnum);
      binv_xe_.resize(jnum), bL_.resize(jnum);
    }
    int *bj = bj_.data();
    double *brsq = brsq_.data(), *binv_r = binv_r_.data(), *binv_xe = binv_xe_.data();
    double *bL = bL_.data();
    const int ti = type[i];
    const double ai = radius[i], xi0 = x[i][0], xi1 = x[i][1], xi2 = x[i][2];

    int m = 0;
    for (int jj = 0; jj < jnum; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      const double d0 = xi0 - x[j][0], d1 = xi1 - x[j][1], d2 = xi2 - x[j][2];
      const double rsq = d0 * d0 + d1 * d1 + d2 * d2;
      const double rc = (ai + radius[j]) * gcut;
      bj[m] = j, brsq[m] = rsq;
      m += (rsq < rc * rc) & (rsq != 0.0);
    }
    for (int k = 0; k < m; ++k) {
      const double r = std::sqrt(brsq[k]);
      const double xe = MR::regularised_gap(MR::reduced_gap(r, ai, radius[bj[k]]), g_min);
      const double inv = 1.0 / (r * xe);  // one division for 1/r and 1/xe
      binv_r[k] = xe * inv, binv_xe[k] = r * inv, bL[k] = -std::log(xe);
    }

    const int *set_i = setflag[ti];
    const MR::LubricationPrefactors *prow = &ptab_[ti * nt1];
    for (int k = 0; k < m; ++k) {
      const int j = bj[k], tj = type[j];
      if (!set_i[tj] && !setflag[tj][ti]) continue;
      const double aj = radius[j];
      const MR::LubricationPrefactors *p = prow + tj;
      if (ai != trad[ti] || aj != trad[tj]) {
        if (ai != ai_c || aj != aj_c) {
          MR::lubrication_prefactors(s_, ai, aj, pc);
          ai_c = ai, aj_c = aj;
        }
        p = &pc;
      }
      const double del[3] = {xi0 - x[j][0], xi1 - x[j][1], xi2 - x[j][2]};
      const double rinv = binv_r[k];
      const double n[3] = {-del[0] * rinv, -del[1] * rinv, -del[2] * rinv};  // from i to j
      MR::LubricationCoeffs c;
      MR::lubrication_coeffs(*p, binv_xe[k], bL[k], c);
      double Fi[3], Ti[3], Tj[3];
      MR::lubrication_pair(c, n, v[i], v[j], omega[i], omega[j], Fi, Ti, Tj);
      for (int q = 0; q < 3; ++q) f[i][q] += Fi[q], torque[i][q] += Ti[q];
      const bool jown = newton_pair || j < nlocal;
      if (jown)
        for (int q = 0; q < 3; ++q) f[j][q] -= Fi[q], torque[j][q] += Tj[q];
      if (vglobal) {
        const double w = jown ? 1.0 : 0.5;
        vir[0] += w * del[0] * Fi[0], vir[1] += w * del[1] * Fi[1];
        vir[2] += w * del[2] * Fi[2], vir[3] += w * del[0] * Fi[1];
        vir[4] += w * del[0] * Fi[2], vir[5] += w * del[1] * Fi[2];
      } else if (vatom) {
        ev_tally_xyz(i, j, nlocal, newton_pair, 0.0, 0.0, Fi[0], Fi[1], Fi[2], del[0], del[1],
                     del[2]);
      }
    }
  }
  if (vglobal)
    for (int k = 0; k < 6; ++k) virial[k] += vir[k];
}
