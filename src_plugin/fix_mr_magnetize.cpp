#include "fix_mr_magnetize.h"

#include <cmath>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_property_atom.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"

#include "mr_dipole.h"
#include "mr_krylov.h"
#include "mr_links.h"
#include "mr_local_field.h"
#include "mr_moment_jacobian.h"
#include "pair_mr_dipole.h"

using namespace LAMMPS_NS;
using namespace FixConst;

const char *const FixMRMagnetize::MOMENT_PROPERTY = "mr_moment";

namespace {
const char *const STYLE = "Fix mr/magnetize";
const char *const FIELD[3] = {"field (x)", "field (y)", "field (z)"};
const int RESTART_VERSION = 1;  // files of 8 values (with the pair settings) read alike
}

FixMRMagnetize::FixMRMagnetize(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), mode_(MODE_EXTERNAL), demag_(false), tolerance_(1e-6),
      max_iter_(50), relax_(0.5), solver_(SOLVER_JACOBI), solve_every_(1), far_slab_(false),
      ff_zlo_(0.0), ff_zhi_(0.0), applied_(MR::APPLIED_H), warned_applied_(false),
      have_moments_(false),
      list_stale_(true), fix_moment_(0), list_(0), pair_(0), target_scale_(0.0),
      last_iterations_(0), last_residual_(0.0), n_unconverged_(0), n_diverged_(0)
{
  if (narg < 4 || strcmp(arg[3], "field") != 0)
    MR_FAIL(lmp, "%s: expected 'fix ID group mr/magnetize field Hx Hy Hz [keywords]', got '%s' "
            "after the style name", STYLE, narg < 4 ? "" : arg[3]);
  if (narg < 7)
    MR_FAIL(lmp, "%s: keyword 'field' needs three values Hx Hy Hz, got %d", STYLE, narg - 4);
  for (int k = 0; k < 3; ++k) Harg_[k].parse(lmp, STYLE, FIELD[k], arg[4 + k]);

  int iarg = 7;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "model") == 0) {
      const char *m = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(m, "three_domain") == 0) {
        curve_ = MR::MagnetizationCurve::three_domain();
        iarg += 2;
      } else if (strcmp(m, "linear") == 0) {
        const double chi = MR::parse_number(lmp, STYLE, "model linear",
                                            MR::value_of(lmp, STYLE, narg, arg, iarg, 2));
        if (!(chi >= 0.0)) MR_FAIL(lmp, "%s: model linear needs chi >= 0, got %g", STYLE, chi);
        curve_ = MR::MagnetizationCurve::linear(chi);
        iarg += 3;
      } else if (strcmp(m, "saturated") == 0) {
        const double Ms = MR::parse_number(lmp, STYLE, "model saturated",
                                           MR::value_of(lmp, STYLE, narg, arg, iarg, 2));
        if (!(Ms > 0.0)) MR_FAIL(lmp, "%s: model saturated needs Ms > 0, got %g", STYLE, Ms);
        curve_ = MR::MagnetizationCurve::saturated(Ms);
        iarg += 3;
      } else {
        MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'model' (three_domain, linear, saturated)",
                STYLE, m);
      }
    } else if (strcmp(kw, "mode") == 0) {
      const char *m = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(m, "external") == 0) mode_ = MODE_EXTERNAL;
      else if (strcmp(m, "local") == 0) mode_ = MODE_LOCAL;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'mode' (external, local)", STYLE, m);
      iarg += 2;
    } else if (strcmp(kw, "demag") == 0) {
      const char *m = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(m, "none") == 0) demag_ = false;
      else if (strcmp(m, "sphere") == 0) demag_ = true;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'demag' (none, sphere)", STYLE, m);
      iarg += 2;
    } else if (strcmp(kw, "tolerance") == 0) {
      tolerance_ = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(tolerance_ > 0.0)) MR_FAIL(lmp, "%s: tolerance must be > 0, got %g", STYLE, tolerance_);
      iarg += 2;
    } else if (strcmp(kw, "max_iter") == 0) {
      max_iter_ = MR::parse_int(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (max_iter_ < 1) MR_FAIL(lmp, "%s: max_iter must be >= 1, got %d", STYLE, max_iter_);
      iarg += 2;
    } else if (strcmp(kw, "solver") == 0) {
      const char *m = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(m, "anderson") == 0) solver_ = SOLVER_ANDERSON;
      else if (strcmp(m, "jacobi") == 0) solver_ = SOLVER_JACOBI;
      else if (strcmp(m, "krylov") == 0) solver_ = SOLVER_KRYLOV;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'solver' (anderson, jacobi, krylov)",
                   STYLE, m);
      iarg += 2;
    } else if (strcmp(kw, "far_field") == 0) {
      const char *m = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(m, "none") == 0) {
        far_slab_ = false;
        iarg += 2;
      } else if (strcmp(m, "slab") == 0) {
        const char *k1 = MR::value_of(lmp, STYLE, narg, arg, iarg, 2);
        const char *v1 = MR::value_of(lmp, STYLE, narg, arg, iarg, 3);
        const char *k2 = MR::value_of(lmp, STYLE, narg, arg, iarg, 4);
        const char *v2 = MR::value_of(lmp, STYLE, narg, arg, iarg, 5);
        if (strcmp(k1, "zlo") != 0 || strcmp(k2, "zhi") != 0)
          MR_FAIL(lmp, "%s: far_field slab needs 'zlo Z0 zhi Z1' (the film's faces), got "
                  "'%s %s %s %s'", STYLE, k1, v1, k2, v2);
        ff_zlo_ = MR::parse_number(lmp, STYLE, "far_field slab zlo", v1);
        ff_zhi_ = MR::parse_number(lmp, STYLE, "far_field slab zhi", v2);
        if (!(ff_zhi_ > ff_zlo_))
          MR_FAIL(lmp, "%s: far_field slab needs zlo < zhi, got zlo %g zhi %g", STYLE, ff_zlo_,
                  ff_zhi_);
        far_slab_ = true;
        iarg += 6;
      } else {
        MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'far_field' (none, slab)", STYLE, m);
      }
    } else if (strcmp(kw, "applied") == 0) {
      const char *m = MR::value_of(lmp, STYLE, narg, arg, iarg);
      if (strcmp(m, "H") == 0) applied_ = MR::APPLIED_H;
      else if (strcmp(m, "B") == 0) applied_ = MR::APPLIED_B;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'applied' (H, B)", STYLE, m);
      iarg += 2;
    } else if (strcmp(kw, "history") == 0) {
      const int depth = MR::parse_int(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (depth < 1 || depth > 50)
        MR_FAIL(lmp, "%s: history must be in 1..50, got %d", STYLE, depth);
      mixer_.set_depth(depth);
      iarg += 2;
    } else if (strcmp(kw, "solve_every") == 0 || strcmp(kw, "every") == 0) {  // every: old name
      solve_every_ = MR::parse_int(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (solve_every_ < 1) MR_FAIL(lmp, "%s: %s must be >= 1, got %d", STYLE, kw, solve_every_);
      iarg += 2;
    } else if (strcmp(kw, "relax") == 0) {
      relax_ = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(relax_ > 0.0 && relax_ <= 1.0))
        MR_FAIL(lmp, "%s: relax must be in (0,1], got %g", STYLE, relax_);
      iarg += 2;
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s'", STYLE, kw);
    }
  }

  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 3;
  peratom_freq = 1;
  restart_global = 1;
  for (int k = 0; k < 3; ++k) st_.H[k] = st_.dir[k] = Hlast_[k] = 0.0;
  st_.aligned = mode_ == MODE_EXTERNAL;
  st_.local = mode_ == MODE_LOCAL;
  st_.moments_step = -1;
  st_.groupbit = groupbit;
}

FixMRMagnetize::~FixMRMagnetize() {}

int FixMRMagnetize::setmask()
{
  return PRE_FORCE | MIN_PRE_FORCE;
}

void FixMRMagnetize::post_create()
{
  // Moments live in a fix property/atom: LIGGGHTS then grows, migrates,
  // forward-communicates and restarts them. All mr/magnetize fixes share it.
  fix_moment_ = static_cast<FixPropertyAtom *>(
      modify->find_fix_property(MOMENT_PROPERTY, "property/atom", "vector", 3, 0, style, false));
  if (!fix_moment_) {
    const char *fixarg[11] = {MOMENT_PROPERTY, "all", "property/atom", MOMENT_PROPERTY, "vector",
                              "yes", "yes", "no", "0.", "0.", "0."};
    fix_moment_ = modify->add_fix_property_atom(11, const_cast<char **>(fixarg), style);
  }
}

void FixMRMagnetize::init()
{
  MR::require_si_units(lmp, STYLE);
  if (!atom->radius_flag)
    MR_FAIL(lmp, "%s requires per-atom radius (atom_style sphere or granular)", STYLE);
  for (int k = 0; k < 3; ++k) Harg_[k].init(lmp, STYLE, FIELD[k]);

  fix_moment_ = static_cast<FixPropertyAtom *>(
      modify->find_fix_property(MOMENT_PROPERTY, "property/atom", "vector", 3, 0, style));
  check_group_overlap();

  pair_ = MR::dipole_pair(lmp);
  if (mode_ == MODE_LOCAL) {
    if (!pair_)
      MR_FAIL(lmp, "%s: mode local needs pair_style mr/dipole (its cutoff bounds the local field)",
              STYLE);
    const int irequest = neighbor->request((void *)this);
    neighbor->requests[irequest]->pair = 0;
    neighbor->requests[irequest]->fix = 1;
    neighbor->requests[irequest]->half = 0;
    neighbor->requests[irequest]->full = 1;
    // occasional (built here after each reneighboring): a perpetual full list
    // would make LIGGGHTS derive the pair's half list from it with the global
    // newton setting, undoing mr/dipole's own newton-on list
    neighbor->requests[irequest]->occasional = 1;
  }
  if (mode_ == MODE_EXTERNAL && applied_ == MR::APPLIED_B)
    MR_FAIL(lmp, "%s: applied B needs mode local (in mode external no particle sees the "
            "film's field)", STYLE);
  if (mode_ == MODE_EXTERNAL && far_slab_)
    MR_FAIL(lmp, "%s: far_field slab needs mode local", STYLE);
  if (far_slab_) {
    if (!domain->xperiodic)
      MR_FAIL(lmp, "%s: far_field slab needs a box periodic in x (a laterally infinite film; "
              "y periodic, or flat y walls as an approximation), got x non-periodic", STYLE);
    if (domain->zperiodic)
      MR_FAIL(lmp, "%s: far_field slab needs a box non-periodic in z (the film's faces are "
              "normal to z), got z periodic", STYLE);
  }
  if ((far_slab_ || (mode_ == MODE_LOCAL && solver_ == SOLVER_KRYLOV)) &&
      MR::magnetize_fixes(lmp).size() > 1)
    MR_FAIL(lmp, "%s %s: far_field slab and solver krylov need a single mr/magnetize fix, "
            "found %d", STYLE, id, (int)MR::magnetize_fixes(lmp).size());
  if (mode_ == MODE_LOCAL && !far_slab_ && applied_ == MR::APPLIED_B && comm->me == 0 &&
      !warned_applied_) {
    warned_applied_ = true;
    MR_WARN(lmp, "%s %s: applied B has no effect without far_field slab (the truncated sum "
            "has no film field)", STYLE, id);
  }
  have_moments_ = false;
}

// LIGGGHTS' granular communication optimization (Comm::setup, Comm::decide in
// comm_I.h) sends as ghosts only the atoms within cutghost/2 + skin/2 + r_i of
// a subdomain face: enough for contacts, not for a dipole pair reaching
// rc = cutoff_factor * R_max >> 2 R. Comm::setup takes cutghost >= this value
// + skin, so 2 rc makes the slab rc + skin + r_i: every partner within the
// neighbor cutoff of a face is a ghost, on every side (newton on and off).
// With the pair's own halo (pair mr/dipole halo) contact-range ghosts suffice.
double FixMRMagnetize::extend_cut_ghost()
{
  PairMRDipole *pair = MR::dipole_pair(lmp);
  return (pair && !pair->own_halo()) ? 2.0 * pair->max_cutoff() : 0.0;
}

void FixMRMagnetize::check_group_overlap()
{
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const std::vector<FixMRMagnetize *> fixes = MR::magnetize_fixes(lmp);
  for (size_t k = 0; k < fixes.size(); ++k) {
    const FixMRMagnetize *other = fixes[k];
    if (other == this) break;  // each pair is checked once, by the later fix
    int mine = 0, all = 0;
    for (int i = 0; i < nlocal; ++i)
      if ((mask[i] & groupbit) && (mask[i] & other->groupbit)) ++mine;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_SUM, world);
    if (all > 0)
      MR_FAIL(lmp, "%s: groups of fixes '%s' and '%s' overlap (%d atoms in both); "
              "each atom may be magnetized by one fix only", STYLE, other->id, id, all);
  }
}

void FixMRMagnetize::init_list(int, NeighList *ptr)
{
  list_ = ptr;
}

void FixMRMagnetize::setup_pre_force(int)
{
  // Modify::setup would reset a just-created property/atom to its defaults
  // after this call; the moments set here are the initial values.
  fix_moment_->just_created = 0;
  update_moments(true);
}

void FixMRMagnetize::pre_force(int)
{
  update_moments(false);
}

void FixMRMagnetize::evaluate_field()
{
  for (int k = 0; k < 3; ++k) st_.H[k] = Harg_[k].finite_value(lmp, STYLE, FIELD[k]);
  if (far_slab_ && (st_.H[0] != 0.0 || st_.H[1] != 0.0))
    MR_FAIL(lmp, "%s: far_field slab needs the field along z (normal to the film's faces), got "
            "(%g, %g, %g) A/m at step " BIGINT_FORMAT, STYLE, st_.H[0], st_.H[1], st_.H[2],
            update->ntimestep);
}

void FixMRMagnetize::update_moments(bool force)
{
  evaluate_field();
  array_atom = fix_moment_->array_atom;

  if (mode_ == MODE_LOCAL) {
    // `solve_every k`: solved on multiples of k, at the start of each run and when the
    // field changes; in between the moments are held (ghosts refreshed after a
    // reneighboring, whose new indices the local list then also needs)
    const double *H = st_.H;
    const bool field_changed = H[0] != Hlast_[0] || H[1] != Hlast_[1] || H[2] != Hlast_[2];
    if (force || solve_every_ == 1 || !have_moments_ || field_changed ||
        update->ntimestep % solve_every_ == 0) {
      solve_local();
      for (int k = 0; k < 3; ++k) Hlast_[k] = H[k];
    } else {
      if (neighbor->ago == 0) {
        fix_moment_->do_forward_comm();
        list_stale_ = true;
      }
      last_iterations_ = 0;
    }
    return;
  }

  // External field: moments depend only on H and the radii, so they are
  // recomputed when H changes, when the ghost set was rebuilt, or when some
  // fix varies radii; otherwise last step's moments (and ghosts) stand.
  bool radii_vary = false;
  for (int ifix = 0; ifix < modify->nfix; ++ifix)
    if (modify->fix[ifix]->rad_mass_vary_flag) radii_vary = true;
  const bool same_field = have_moments_ && st_.H[0] == Hlast_[0] && st_.H[1] == Hlast_[1] &&
                          st_.H[2] == Hlast_[2];
  if (!force && same_field && neighbor->ago != 0 && !radii_vary) return;

  set_external_moments();
  fix_moment_->do_forward_comm();
  last_iterations_ = 0;
  last_residual_ = 0.0;
}

// The moments along the applied field; its direction is normalized here only and
// published (st_.dir) for the pair's aligned kernel.
void FixMRMagnetize::set_external_moments()
{
  const double *H = st_.H;
  const double Hmag = std::sqrt(MR::dot3(H, H));
  const double M = MR::magnetization(curve_, Hmag, demag_);
  double *dir = st_.dir;
  for (int k = 0; k < 3; ++k) dir[k] = Hmag > 0.0 ? H[k] / Hmag : 0.0;

  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double m = M * MR::FOUR_THIRDS_PI * r * r * r;
    for (int k = 0; k < 3; ++k) mom[i][k] = m * dir[k];
  }
  for (int k = 0; k < 3; ++k) Hlast_[k] = H[k];
  have_moments_ = true;
  st_.moments_step = update->ntimestep;
}

// One Jacobi sweep (mr_local_field.h) over the pair's cutoff, from the current moments.
// Returns the largest |target - m_i| relative to the largest target (all ranks).
double FixMRMagnetize::local_sweep()
{
  const int nlocal = atom->nlocal;
  if ((int)newmom_.size() < 3 * nlocal) newmom_.resize(3 * nlocal);
  const MR::DipoleAtoms atoms = {atom->x, atom->radius, fix_moment_->array_atom};
  const MR::PartnerLists lists = {list_->inum, list_->ilist, list_->numneigh, list_->firstneigh,
                                  NEIGHMASK};
  double loc[2], glob[2];
  std::vector<double> dHz;
  if (far_slab_) {  // the film's term from the current moments' Ms
    std::vector<double> v;
    moments_to_vector(v);
    far_field_offsets(film_Ms(v), dHz);
  }
  MR::local_targets(atoms, lists, atom->mask, groupbit, 0.5 * pair_->cutoff_factor(), curve_,
                    demag_, st_.H, &newmom_[0], loc[0], loc[1], far_slab_ ? &dHz[0] : 0);
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, world);
  target_scale_ = glob[1];
  if (glob[1] == 0.0) return glob[0] == 0.0 ? 0.0 : HUGE_VAL;
  return glob[0] / glob[1];
}

// The next moments from the last sweep's targets: relaxed, m + w (target - m), or
// Anderson mixing (mr_anderson.h) of the sweeps of this solve, whose normal equations
// are summed over all ranks, so the result does not depend on the rank count.
void FixMRMagnetize::apply_sweep()
{
  double **mom = fix_moment_->array_atom;
  const int *mask = atom->mask;
  const int n3 = 3 * atom->nlocal;
  std::vector<double> x(n3, 0.0), f(n3, 0.0), sums, glob, next(n3);
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    for (int k = 0; k < 3; ++k) {
      x[3 * i + k] = mom[i][k];
      f[3 * i + k] = newmom_[3 * i + k] - mom[i][k];
    }
  }
  if (solver_ == SOLVER_ANDERSON) {
    mixer_.record(x, f, sums);
    glob.resize(sums.size());
    if (!sums.empty())
      MPI_Allreduce(&sums[0], &glob[0], (int)sums.size(), MPI_DOUBLE, MPI_SUM, world);
    mixer_.next(glob, relax_, next);
  } else {
    for (int q = 0; q < n3; ++q) next[q] = x[q] + relax_ * f[q];
  }
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    for (int k = 0; k < 3; ++k) mom[i][k] = next[3 * i + k];
  }
  fix_moment_->do_forward_comm();
  st_.moments_step = update->ntimestep;
}

void FixMRMagnetize::solve_local()
{
  // Warm start from last step's moments; from the external-field moments at
  // the start of a run or when there are none yet.
  if (!have_moments_) set_external_moments();
  fix_moment_->do_forward_comm();
  if (neighbor->ago == 0 || list_stale_) {
    neighbor->build_one(list_->index);
    list_stale_ = false;
  }

  if (far_slab_) check_film();
  if (solver_ == SOLVER_KRYLOV) {
    solve_krylov();
    have_moments_ = true;
    return;
  }

  double res = 0.0;
  int it = 0;
  bool diverged = false;
  // Converged moments are kept as they are (the last sweep is not applied),
  // so a continued or restarted run that starts from them does not move them.
  double scale_first = 0.0, res_best = HUGE_VAL;
  mixer_.reset();
  while (it < max_iter_) {
    res = local_sweep();
    if (it == 0) scale_first = target_scale_;
    ++it;
    if (!(res == res) || res > 1e3) {  // NaN or runaway (e.g. chi beyond the point-dipole limit)
      diverged = true;
      break;
    }
    if (res < tolerance_) break;
    if (solver_ == SOLVER_ANDERSON && res > 10.0 * res_best)
      mixer_.reset();  // mixing went astray: restart it from here
    apply_sweep();
    res_best = res < res_best ? res : res_best;
  }
  // Out of sweeps with the moments still growing (an unbounded linear curve past
  // the point-dipole limit): the fixed point repels. A slowly converging solve is
  // not reset: the next step continues from where this one stopped.
  if (!diverged && res >= tolerance_ && it > 1 && target_scale_ > 10.0 * scale_first)
    diverged = true;
  last_iterations_ = it;
  last_residual_ = res;

  if (diverged) {
    ++n_diverged_;
    set_external_moments();
    fix_moment_->do_forward_comm();
    if (comm->me == 0 && n_diverged_ == 1)
      MR_WARN(lmp, "%s %s: local-field iteration diverged at step " BIGINT_FORMAT " (residual %g "
              "after %d sweeps); moments reset to the external-field values. Use a smaller "
              "'relax', demag sphere, or mode external (further cases counted in f_%s[6])",
              STYLE, id, update->ntimestep, res, it, id);
  } else if (res >= tolerance_) {
    ++n_unconverged_;
    if (comm->me == 0 && n_unconverged_ == 1)
      MR_WARN(lmp, "%s %s: local-field iteration reached max_iter %d at step " BIGINT_FORMAT
              " with residual %g > tolerance %g (further cases counted in f_%s[6])", STYLE, id,
              max_iter_, update->ntimestep, res, tolerance_, id);
  }
  have_moments_ = true;
}

// ---- far field (doc/far_field.md) ---------------------------------------------------

void FixMRMagnetize::moments_to_vector(std::vector<double> &v) const
{
  double **mom = fix_moment_->array_atom;
  const int *mask = atom->mask;
  v.assign(3 * atom->nlocal, 0.0);
  for (int i = 0; i < atom->nlocal; ++i)
    if (mask[i] & groupbit)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = mom[i][k];
}

void FixMRMagnetize::vector_to_moments(const std::vector<double> &v)
{
  double **mom = fix_moment_->array_atom;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i)
    if (mask[i] & groupbit)
      for (int k = 0; k < 3; ++k) mom[i][k] = v[3 * i + k];
  fix_moment_->do_forward_comm();
}

double FixMRMagnetize::film_Ms(const std::vector<double> &v) const
{
  double loc = 0.0, glob = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) loc += v[3 * i + 2];
  MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE, MPI_SUM, world);
  return MR::farfield_Ms(glob, domain->xprd, domain->yprd, ff_zlo_, ff_zhi_);
}

// The cutoff sphere of the truncated sum: the pair's cutoff_factor (R_i + R_j)/2 at equal
// radii (check_film requires them).
double FixMRMagnetize::far_rc() const
{
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i)
    if (mask[i] & groupbit) return pair_->cutoff_factor() * atom->radius[i];
  return 0.0;
}

void FixMRMagnetize::far_field_offsets(double Ms, std::vector<double> &dHz) const
{
  const int *mask = atom->mask;
  const double rc = far_rc();
  dHz.assign(atom->nlocal + 1, 0.0);
  for (int i = 0; i < atom->nlocal; ++i)
    if (mask[i] & groupbit)
      dHz[i] = MR::farfield_term(applied_, Ms, atom->x[i][2], ff_zlo_, ff_zhi_, rc);
}

// Every magnetic centre inside the film, equal magnetic radii (one cutoff sphere).
void FixMRMagnetize::check_film()
{
  const int *mask = atom->mask;
  double loc[3] = {0.0, -HUGE_VAL, -HUGE_VAL}, glob[3];  // outside count, max R, max -R
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    if (!MR::farfield_inside(atom->x[i][2], ff_zlo_, ff_zhi_)) loc[0] += 1.0;
    loc[1] = std::fmax(loc[1], atom->radius[i]);
    loc[2] = std::fmax(loc[2], -atom->radius[i]);
  }
  MPI_Allreduce(&loc[0], &glob[0], 1, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(&loc[1], &glob[1], 2, MPI_DOUBLE, MPI_MAX, world);
  if (glob[0] > 0.0)
    MR_FAIL(lmp, "%s %s: far_field slab: %d magnetic particle centres outside the film zlo %g "
            "zhi %g at step " BIGINT_FORMAT, STYLE, id, (int)glob[0], ff_zlo_, ff_zhi_,
            update->ntimestep);
  if (glob[1] + glob[2] > 1e-12 * glob[1])
    MR_FAIL(lmp, "%s %s: far_field slab needs equal radii of the magnetic particles (one "
            "cutoff sphere), got %g to %g", STYLE, id, -glob[2], glob[1]);
}

// ---- solver krylov (doc/far_field.md, "Solvers") ------------------------------------

double FixMRMagnetize::global_dot(const std::vector<double> &a,
                                  const std::vector<double> &b) const
{
  double loc = MR::serial_dot(a, b), glob = 0.0;
  MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE, MPI_SUM, world);
  return glob;
}

// T v: the field of the moments v (no H0) at each magnetic atom, through the moment
// array and its ghosts (the caller restores the moments), plus the far-field term of Ms(v).
void FixMRMagnetize::apply_T(const std::vector<double> &v, std::vector<double> &Tv)
{
  vector_to_moments(v);
  const MR::DipoleAtoms atoms = {atom->x, atom->radius, fix_moment_->array_atom};
  const int *mask = atom->mask;
  const double zero[3] = {0.0, 0.0, 0.0}, half_cutf = 0.5 * pair_->cutoff_factor();
  Tv.assign(v.size(), 0.0);
  for (int ii = 0; ii < list_->inum; ++ii) {
    const int i = list_->ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    MR::local_field(atoms, i, list_->firstneigh[i], list_->numneigh[i], NEIGHMASK, half_cutf,
                    zero, &Tv[3 * i]);
  }
  if (far_slab_) {
    std::vector<double> dHz;
    far_field_offsets(film_Ms(v), dHz);
    for (int i = 0; i < atom->nlocal; ++i) Tv[3 * i + 2] += dHz[i];
  }
}

void FixMRMagnetize::solve_krylov()
{
  const int nlocal = atom->nlocal, *mask = atom->mask;
  const double *radius = atom->radius;
  std::vector<double> m, H0(3 * nlocal, 0.0);
  moments_to_vector(m);
  for (int i = 0; i < nlocal; ++i)
    if (mask[i] & groupbit)
      for (int k = 0; k < 3; ++k) H0[3 * i + k] = st_.H[k];
  const MR::DotProduct dot = [this](const MR::Vec &a, const MR::Vec &b) {
    return global_dot(a, b);
  };
  const MR::LinearOperator T = [this](const MR::Vec &v, MR::Vec &y) { apply_T(v, y); };
  const int restart = 30;
  int applications = 0;
  double res = 0.0;
  bool converged = false, breakdown = false;
  if (curve_.kind == MR::CURVE_LINEAR) {
    // (diag(1/alpha) - T) m = H0, alpha = chi_eff V; atoms outside the group: identity
    const double chi = curve_.chi, chi_eff = demag_ ? chi / (1.0 + chi / 3.0) : chi;
    std::vector<double> alpha(3 * nlocal, 1.0);
    for (int i = 0; i < nlocal; ++i)
      if (mask[i] & groupbit)
        for (int k = 0; k < 3; ++k)
          alpha[3 * i + k] = chi_eff * MR::FOUR_THIRDS_PI * radius[i] * radius[i] * radius[i];
    const MR::LinearOperator A = [&](const MR::Vec &v, MR::Vec &y) {
      apply_T(v, y);
      for (int i = 0; i < nlocal; ++i)
        for (int k = 0; k < 3; ++k) {
          const int q = 3 * i + k;
          y[q] = (mask[i] & groupbit) ? v[q] / alpha[q] - y[q] : v[q];
        }
    };
    if (chi_eff == 0.0) {
      m.assign(3 * nlocal, 0.0);
      converged = true;
    } else {
      // far field: A nonsymmetric (GMRES); without it symmetric (CG)
      const MR::KrylovResult r =
          far_slab_ ? MR::gmres(A, H0, m, restart, tolerance_, max_iter_, dot, &alpha)
                    : MR::conjugate_gradient(A, H0, m, tolerance_, max_iter_, dot, &alpha);
      applications = r.applications;
      res = r.residual;
      converged = r.converged;
      breakdown = r.breakdown;
    }
  } else {
    const MR::MomentCurve g = [&](int i, const double *H, double *mi, double *J) {
      if (!(mask[i] & groupbit)) {
        for (int k = 0; k < 3; ++k) mi[k] = 0.0;
        for (int k = 0; k < 9; ++k) J[k] = 0.0;
        return;
      }
      MR::moment_and_jacobian(curve_, demag_, radius[i], H, mi, J);
    };
    const MR::NewtonKrylovResult r =
        MR::newton_krylov(T, H0, g, m, tolerance_, max_iter_, restart, dot);
    applications = r.applications;
    res = r.residual;
    converged = r.converged;
    breakdown = !(res == res) || res > 1e3;
  }
  last_iterations_ = applications;
  last_residual_ = res;
  if (breakdown) {
    // the point-dipole polarization catastrophe: 1/alpha - T not positive definite
    ++n_diverged_;
    set_external_moments();
    fix_moment_->do_forward_comm();
    if (comm->me == 0 && n_diverged_ == 1)
      MR_WARN(lmp, "%s %s: solver krylov: the mutual-induction system has no bounded solution "
              "at step " BIGINT_FORMAT " (residual %g after %d field evaluations): point dipoles "
              "in contact polarize without bound at this susceptibility. Use demag sphere; "
              "moments reset to the external-field values (further cases in f_%s[6])",
              STYLE, id, update->ntimestep, res, applications, id);
    return;
  }
  vector_to_moments(m);
  st_.moments_step = update->ntimestep;
  if (!converged) {
    ++n_unconverged_;
    if (comm->me == 0 && n_unconverged_ == 1)
      MR_WARN(lmp, "%s %s: solver krylov reached max_iter %d field evaluations at step "
              BIGINT_FORMAT " with residual %g > tolerance %g (further cases counted in "
              "f_%s[6])", STYLE, id, max_iter_, update->ntimestep, res, tolerance_, id);
  }
}

double FixMRMagnetize::compute_vector(int n)
{
  switch (n) {
    case 0: return last_iterations_;
    case 1: return last_residual_;
    case 2: return st_.H[0];
    case 3: return st_.H[1];
    case 4: return st_.H[2];
    case 5: return n_unconverged_ + n_diverged_;
    default: return 0.0;
  }
}

void FixMRMagnetize::write_restart(FILE *fp)
{
  // the fix's own settings only (pair mr/dipole writes and compares its own)
  const double list[6] = {(double)RESTART_VERSION, (double)curve_.kind, curve_.chi, curve_.Ms,
                          (double)mode_, demag_ ? 1.0 : 0.0};
  MR::write_restart_list(lmp, fp, list, 6);
}

void FixMRMagnetize::restart(char *buf)
{
  const double *list = (const double *)buf;
  static const char *const kinds[3] = {"three_domain", "linear", "saturated"};
  static const char *const modes[2] = {"external", "local"};
  if ((int)list[0] != RESTART_VERSION) return;
  const int kind = (int)list[1];
  const bool changed = kind != curve_.kind || list[2] != curve_.chi || list[3] != curve_.Ms ||
                       (int)list[4] != mode_ || (list[5] != 0.0) != demag_;
  if (changed && comm->me == 0 && kind >= 0 && kind < 3)
    MR_WARN(lmp, "%s %s: the restart file was written with model %s (chi %g, Ms %g), mode %s, "
            "demag %s; this input sets model %s (chi %g, Ms %g), mode %s, demag %s. "
            "The moments continue under the new settings",
            STYLE, id, kinds[kind], list[2], list[3], modes[(int)list[4] ? 1 : 0],
            list[5] != 0.0 ? "sphere" : "none", kinds[curve_.kind], curve_.chi, curve_.Ms,
            modes[mode_], demag_ ? "sphere" : "none");
}
