#include "fix_mr_magnetize.h"

#include <cmath>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_property_atom.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"

#include "mr_dipole.h"
#include "mr_local_field.h"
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
      max_iter_(50), relax_(0.5), solver_(SOLVER_JACOBI), solve_every_(1), have_moments_(false),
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
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'solver' (anderson, jacobi)", STYLE, m);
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
  MR::local_targets(atoms, lists, atom->mask, groupbit, 0.5 * pair_->cutoff_factor(), curve_,
                    demag_, st_.H, &newmom_[0], loc[0], loc[1]);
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
