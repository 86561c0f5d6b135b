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
#include "mr_links.h"
#include "mr_outputs.h"
#include "mr_reach.h"
#include "mr_record.h"
#include "pair_mr_dipole.h"

using namespace LAMMPS_NS;
using namespace FixConst;

const char *const FixMRMagnetize::MOMENT_PROPERTY = "mr_moment";

namespace {
// solver krylov's records of the previous solve (restarted with the moments: a run resumed
// at the restart's step goes on from both; any other run starts from the external-field
// moments); the step -1 marks an atom without one
const char *const PREVIOUS_PROPERTY = "mr_moment_previous";
const char *const STYLE = "Fix mr/magnetize";
const char *const FIELD[3] = {"field (x)", "field (y)", "field (z)"};
const char *const H_RECORD[3] = {"H_x", "H_y", "H_z"};  // the restart record's solved field
}

FixMRMagnetize::FixMRMagnetize(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), have_moments_(false), list_stale_(true),
      new_lists_(true),
      fix_moment_(0), fix_prev_(0), solved_step_(-1), prev_step_(-1), list_(0), pair_(0),
      last_iterations_(0),
      last_residual_(0.0), n_unconverged_(0), n_diverged_(0), image_energy_(0.0), list_step_(-1), img_step_(-1), img_table_pending_(true)
{
  if (narg < 4 || strcmp(arg[3], "field") != 0)
    MR_FAIL(lmp, "%s: expected 'fix ID group mr/magnetize field Hx Hy Hz [keywords]', got '%s' "
            "after the style name", STYLE, narg < 4 ? "" : arg[3]);
  if (narg < 7)
    MR_FAIL(lmp, "%s: keyword 'field' needs three values Hx Hy Hz, got %d", STYLE, narg - 4);
  for (int k = 0; k < 3; ++k) Harg_[k].parse(lmp, STYLE, FIELD[k], arg[4 + k]);
  set_.parse(lmp, STYLE, narg - 7, arg + 7);
  mixer_.set_depth(set_.history);

  MR::declare_vector(this, 7, false);
  virial_flag = set_.faces.on ? 1 : 0;  // the images' forces tally a virial
  MR::declare_peratom(this, 3);
  restart_global = 1;
  for (int k = 0; k < 3; ++k) st_.H[k] = st_.dir[k] = Hlast_[k] = 0.0;
  st_.aligned = !set_.local();
  st_.local = set_.local();
  st_.moments_step = -1;
  st_.groupbit = groupbit;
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
  if (!krylov()) return;
  fix_prev_ = static_cast<FixPropertyAtom *>(modify->find_fix_property(
      PREVIOUS_PROPERTY, "property/atom", "vector", 5, 0, style, false));
  if (!fix_prev_) {
    const char *fixarg[13] = {PREVIOUS_PROPERTY, "all", "property/atom", PREVIOUS_PROPERTY,
                              "vector", "yes", "no", "no", "0.", "0.", "0.", "-1.", "-1."};
    fix_prev_ = modify->add_fix_property_atom(13, const_cast<char **>(fixarg), style);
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
  if (krylov())
    fix_prev_ = static_cast<FixPropertyAtom *>(
        modify->find_fix_property(PREVIOUS_PROPERTY, "property/atom", "vector", 5, 0, style));
  solved_step_ = prev_step_ = -1;
  new_lists_ = true;  // the group may have changed between runs

  pair_ = MR::dipole_pair(lmp);
  if (set_.faces.on) init_pole_faces();
  if (set_.local() || set_.faces.on) {
    if (!pair_ && set_.local())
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
  set_.check(lmp, STYLE, id, (int)MR::magnetize_fixes(lmp).size(), warned_);
  have_moments_ = false;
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

void FixMRMagnetize::setup_pre_force(int)
{
  // Modify::setup would reset a just-created property/atom to its defaults
  // after this call; the moments set here are the initial values.
  fix_moment_->just_created = 0;
  if (fix_prev_) fix_prev_->just_created = 0;
  if (!resume_solve()) update_moments(true);
}

// A run resumed from a restart written at this step (mode local) goes on from the restart's
// moments, of the field they were solved for (another field of the input is solved for next
// step), and its records (solver krylov) for the warm start, as the uninterrupted run does.
// Solving them again here from the external-field moments, as a run starts, gave other moments
// within the tolerance (magnet physical, paper cell: forces 1.8e-6 of the largest off).
bool FixMRMagnetize::resume_solve()
{
  const RestartSolve r = from_restart_;
  from_restart_ = RestartSolve();
  if (!set_.local() || r.step != update->ntimestep || r.moments_step < 0) return false;
  evaluate_field();
  for (int k = 0; k < 3; ++k) Hlast_[k] = r.H[k];
  array_atom = fix_moment_->array_atom;
  fix_moment_->do_forward_comm();
  build_list();  // as on the restart's step, a reneighboring (LIGGGHTS' on restart steps)
  if (krylov()) solved_step_ = r.solved_step, prev_step_ = r.prev_step;
  st_.moments_step = r.moments_step;
  have_moments_ = true;
  last_iterations_ = 0;
  last_residual_ = 0.0;
  return true;
}

void FixMRMagnetize::pre_force(int)
{
  update_moments(false);
}

void FixMRMagnetize::evaluate_field()
{
  for (int k = 0; k < 3; ++k) st_.H[k] = Harg_[k].finite_value(lmp, STYLE, FIELD[k]);
  if (set_.far_slab && (st_.H[0] != 0.0 || st_.H[1] != 0.0))
    MR_FAIL(lmp, "%s: far_field slab needs the field along z (normal to the film's faces), got "
            "(%g, %g, %g) A/m at step " BIGINT_FORMAT, STYLE, st_.H[0], st_.H[1], st_.H[2],
            update->ntimestep);
}

void FixMRMagnetize::update_moments(bool force)
{
  evaluate_field();
  array_atom = fix_moment_->array_atom;

  if (set_.local()) {
    // `solve_every k`: solved on multiples of k, at the start of each run and when the
    // field changes; in between the moments are held (ghosts refreshed after a
    // reneighboring, whose new indices the local list then also needs)
    const double *H = st_.H;
    const bool field_changed = H[0] != Hlast_[0] || H[1] != Hlast_[1] || H[2] != Hlast_[2];
    if (force || set_.solve_every == 1 || !have_moments_ || field_changed ||
        update->ntimestep % set_.solve_every == 0) {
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
  const double M = MR::magnetization(set_.curve, Hmag, set_.demag);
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
// Returns the largest |target - m_i| relative to the largest target, scale (all ranks).
double FixMRMagnetize::local_sweep(double &scale)
{
  const int nlocal = atom->nlocal;
  if ((int)newmom_.size() < 3 * nlocal) newmom_.resize(3 * nlocal);
  const MR::DipoleAtoms atoms = {atom->x, atom->radius, fix_moment_->array_atom};
  const MR::PartnerLists lists = {list_->inum, list_->ilist, list_->numneigh, list_->firstneigh,
                                  NEIGHMASK};
  double loc[2], glob[2];
  std::vector<double> dHz, v;
  if (set_.far_slab) {  // the film's term from the current moments' Ms
    const MR::GroupAtoms g = group_atoms();
    const MR::FilmSlab f = film();
    MR::pack_moments(g, fix_moment_->array_atom, v);
    MR::film_offsets(g, f, MR::film_Ms(g, f, v, [this](double x) { return global_sum(x); }), dHz);
  }
  MR::local_targets(atoms, lists, atom->mask, groupbit,
                    MR::dipole_reach_per_sigma(pair_->cutoff_factor()), set_.curve,
                    set_.demag, st_.H, &newmom_[0], loc[0], loc[1], set_.far_slab ? &dHz[0] : 0,
                    set_.faces.on ? &set_.faces : 0);
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, world);
  scale = glob[1];
  if (glob[1] == 0.0) return glob[0] == 0.0 ? 0.0 : HUGE_VAL;
  return glob[0] / glob[1];
}

// The next moments from the last sweep's targets: relaxed, m + w (target - m), or
// Anderson mixing (mr_anderson.h) of the sweeps of this solve, whose normal equations
// are summed over all ranks, so the result does not depend on the rank count.
void FixMRMagnetize::apply_sweep()
{
  const MR::GroupAtoms g = group_atoms();
  const int n3 = 3 * g.nlocal;
  std::vector<double> x, f(n3, 0.0), sums, glob, next(n3);
  MR::pack_moments(g, fix_moment_->array_atom, x);
  for (int q = 0; q < n3; ++q)
    if (g.in(q / 3)) f[q] = newmom_[q] - x[q];
  if (set_.solver == MR::MagnetizeSettings::SOLVER_ANDERSON) {
    mixer_.record(x, f, sums);
    glob.resize(sums.size());
    if (!sums.empty())
      MPI_Allreduce(&sums[0], &glob[0], (int)sums.size(), MPI_DOUBLE, MPI_SUM, world);
    mixer_.next(glob, set_.relax, next);
  } else {
    for (int q = 0; q < n3; ++q) next[q] = x[q] + set_.relax * f[q];
  }
  vector_to_moments(next);
  st_.moments_step = update->ntimestep;
}

void FixMRMagnetize::solve_local()
{
  // Warm start from last step's moments; from the external-field moments at
  // the start of a run or when there are none yet.
  if (!have_moments_) set_external_moments();
  fix_moment_->do_forward_comm();
  if (neighbor->ago == 0 || list_stale_) build_list();

  if (set_.far_slab) check_film();
  if (set_.solver == MR::MagnetizeSettings::SOLVER_KRYLOV) {
    solve_krylov();
    have_moments_ = true;
    return;
  }

  mixer_.reset();
  const bool anderson = set_.solver == MR::MagnetizeSettings::SOLVER_ANDERSON;
  const MR::SweepSolve r = MR::solve_sweeps(
      [this](double &scale) { return local_sweep(scale); }, [this]() { apply_sweep(); },
      anderson ? [this]() { mixer_.reset(); } : std::function<void()>(), set_.tolerance,
      set_.max_iter);
  const int it = last_iterations_ = r.sweeps;
  const double res = last_residual_ = r.residual;
  if (r.diverged) {
    if (reset_diverged())
      MR_WARN(lmp, "%s %s: local-field iteration diverged at step " BIGINT_FORMAT " (residual %g "
              "after %d sweeps); moments reset to the external-field values. Use a smaller "
              "'relax', demag sphere, or mode external (further cases counted in f_%s[6])",
              STYLE, id, update->ntimestep, res, it, id);
  } else if (res >= set_.tolerance && count_unconverged()) {
    MR_WARN(lmp, "%s %s: local-field iteration reached max_iter %d at step " BIGINT_FORMAT
            " with residual %g > tolerance %g (further cases counted in f_%s[6])", STYLE, id,
            set_.max_iter, update->ntimestep, res, set_.tolerance, id);
  }
  have_moments_ = true;
}

// A solve that diverged: the external-field moments instead; true where the (first) warning
// is due. An unconverged one is counted; true likewise.
bool FixMRMagnetize::reset_diverged()
{
  set_external_moments();
  fix_moment_->do_forward_comm();
  return ++n_diverged_ == 1 && comm->me == 0;
}

bool FixMRMagnetize::count_unconverged()
{
  return ++n_unconverged_ == 1 && comm->me == 0;
}

// ---- far field and solver krylov (mr_film_solve.h; doc/far_field.md) ------------------

MR::GroupAtoms FixMRMagnetize::group_atoms() const
{
  const MR::GroupAtoms g = {atom->nlocal, atom->mask, groupbit, atom->x, atom->radius};
  return g;
}

// The cutoff sphere of the truncated sum: the pair's cutoff_factor (R_i + R_j)/2 at equal
// radii (check_film requires them).
MR::FilmSlab FixMRMagnetize::film() const
{
  const MR::FilmSlab f = {set_.applied, set_.zlo, set_.zhi, domain->xprd, domain->yprd,
                          MR::film_rc(group_atoms(), pair_->cutoff_factor()), set_.faces.on};
  return f;
}

double FixMRMagnetize::global_sum(double v) const
{
  double glob = 0.0;
  MPI_Allreduce(&v, &glob, 1, MPI_DOUBLE, MPI_SUM, world);
  return glob;
}

// Every magnetic centre inside the film, equal magnetic radii (one cutoff sphere).
void FixMRMagnetize::check_film()
{
  const MR::FilmCheck loc = MR::film_check(group_atoms(), film());
  double glob[3];
  MPI_Allreduce(&loc.outside, &glob[0], 1, MPI_DOUBLE, MPI_SUM, world);
  const double mx[2] = {loc.rmax, loc.minus_rmin};
  MPI_Allreduce(mx, &glob[1], 2, MPI_DOUBLE, MPI_MAX, world);
  if (glob[0] > 0.0)
    MR_FAIL(lmp, "%s %s: far_field slab: %d magnetic particle centres outside the film zlo %g "
            "zhi %g at step " BIGINT_FORMAT, STYLE, id, (int)glob[0], set_.zlo, set_.zhi,
            update->ntimestep);
  if (glob[1] + glob[2] > 1e-12 * glob[1])
    MR_FAIL(lmp, "%s %s: far_field slab needs equal radii of the magnetic particles (one "
            "cutoff sphere), got %g to %g", STYLE, id, -glob[2], glob[1]);
}

bool FixMRMagnetize::krylov() const
{
  return set_.local() && set_.solver == MR::MagnetizeSettings::SOLVER_KRYLOV;
}

void FixMRMagnetize::vector_to_moments(const std::vector<double> &v)
{
  MR::unpack_moments(group_atoms(), v, fix_moment_->array_atom);
  fix_moment_->do_forward_comm();
}

// T v through the moment array and its ghosts (the caller restores the moments).
void FixMRMagnetize::apply_T(const std::vector<double> &v, std::vector<double> &Tv)
{
  vector_to_moments(v);
  const MR::FilmSlab f = set_.far_slab ? film() : MR::FilmSlab();
  MR::field_operator(tensors_, fix_moment_->array_atom, group_atoms(), set_.far_slab ? &f : 0,
                     [this](double x) { return global_sum(x); }, v, Tv);
  if (set_.faces.on) add_images_to(Tv);
}

void FixMRMagnetize::solve_krylov()
{
  const MR::GroupAtoms g = group_atoms();
  const bigint step = update->ntimestep;
  {  // the positions are fixed during the solve: the pairs' table once, at the first T v
    const MR::DipoleAtoms atoms = {atom->x, atom->radius, fix_moment_->array_atom};
    const MR::PartnerLists lists = {list_->inum, list_->ilist, list_->numneigh,
                                    list_->firstneigh, NEIGHMASK};
    img_table_pending_ = true;
    tensors_.set_pairs(atoms, lists, atom->mask, groupbit, atom->nlocal,
                       atom->nlocal + atom->nghost,
                       MR::dipole_reach_per_sigma(pair_->cutoff_factor()), new_lists_);
    new_lists_ = false;
  }
  std::vector<double> &m = krylov_m_;
  MR::pack_moments(g, fix_moment_->array_atom, m);
  // The warm start: the last solve's moments extrapolated from the solve before it (the
  // residual of the start then shrinks like the square of the step); the last solve's
  // moments become the records
  if (solved_step_ >= 0 && step > solved_step_) {
    MR::warm_start_moments(g, (double)prev_step_, (double)solved_step_, (double)step,
                           fix_prev_->array_atom, m);
    prev_step_ = solved_step_;
  }
  const MR::DotProduct dot = [this](const MR::Vec &a, const MR::Vec &b) {
    return global_sum(MR::serial_dot(a, b));
  };
  const MR::LinearOperator T = [this](const MR::Vec &v, MR::Vec &y) { apply_T(v, y); };
  const MR::MomentSolve r = MR::solve_moments_krylov(g, set_.curve, set_.demag, st_.H,
                                                     set_.far_slab, set_.tolerance,
                                                     set_.max_iter, T, dot, m,
                                                     &krylov_work_);
  last_iterations_ = r.applications;
  last_residual_ = r.residual;
  if (r.breakdown) {
    solved_step_ = prev_step_ = -1;  // the external-field moments: no records to go on from
    // the point-dipole polarization catastrophe: 1/alpha - T not positive definite
    if (reset_diverged())
      MR_WARN(lmp, "%s %s: solver krylov: the mutual-induction system has no bounded solution "
              "at step " BIGINT_FORMAT " (residual %g after %d field evaluations): point dipoles "
              "in contact polarize without bound at this susceptibility. Use demag sphere; "
              "moments reset to the external-field values (further cases in f_%s[6])",
              STYLE, id, update->ntimestep, r.residual, r.applications, id);
    return;
  }
  vector_to_moments(m);
  st_.moments_step = solved_step_ = step;
  if (!r.converged && count_unconverged())
    MR_WARN(lmp, "%s %s: solver krylov reached max_iter %d field evaluations at step "
            BIGINT_FORMAT " with residual %g > tolerance %g (further cases counted in "
            "f_%s[6])", STYLE, id, set_.max_iter, update->ntimestep, r.residual,
            set_.tolerance, id);
}

double FixMRMagnetize::compute_vector(int n)
{
  const double v[7] = {(double)last_iterations_, last_residual_, st_.H[0], st_.H[1], st_.H[2],
                       (double)(n_unconverged_ + n_diverged_), image_energy_};
  return n >= 0 && n < 7 ? v[n] : 0.0;
}

// the fix's own settings only (pair mr/dipole writes and compares its own)
void FixMRMagnetize::write_restart(FILE *fp)
{
  MR::Record s;
  s.add("at_step", (double)update->ntimestep), s.add("moments_step", (double)st_.moments_step);
  s.add("solved_step", (double)solved_step_), s.add("prev_step", (double)prev_step_);
  for (int k = 0; k < 3; ++k) s.add(H_RECORD[k], Hlast_[k]);
  set_.write(lmp, fp, s);
}

void FixMRMagnetize::restart(char *buf)
{
  MR::MagnetizeSettings was;
  bool full = false;
  if (was.read(buf, full)) set_.compare_with_restart(lmp, STYLE, id, was, full);
  MR::Record r;
  if (!MR::Record::is_record(buf) || !r.parse(buf, (size_t)-1)) return;
  from_restart_.step = (bigint)r.get("at_step", -1.0);
  from_restart_.moments_step = (bigint)r.get("moments_step", -1.0);
  from_restart_.solved_step = (bigint)r.get("solved_step", -1.0);
  from_restart_.prev_step = (bigint)r.get("prev_step", -1.0);
  for (int k = 0; k < 3; ++k) from_restart_.H[k] = r.get(H_RECORD[k], 0.0);
}
