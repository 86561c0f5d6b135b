#include "fix_mr_faxen.h"

#include <cmath>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "output.h"
#include "signal_handling.h"
#include "update.h"

#include "mr_keywords.h"
#include "mr_outputs.h"
#include "mr_record.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *const STYLE = "Fix mr/faxen";
const char *const VLO[3] = {"vlo (x)", "vlo (y)", "vlo (z)"};
const char *const VHI[3] = {"vhi (x)", "vhi (y)", "vhi (z)"};
}

FixMRFaxen::FixMRFaxen(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), vort_(0.5), explicit_(false), viscosity_set_(false),
      couette_set_(false), walls_(false), eta_now_(0.0), flow_step_(-1), in_flow_(false),
      saved_(0), saved_step_(-1), nsaved_(0)
{
  wall_group_[0] = wall_group_[1] = -1;
  typedef MR::Keyword K;
  const MR::KeywordTable table = {{
      K::custom("viscosity", [=](int n, char **a, int i) {
        eta_.parse(lmp, STYLE, "viscosity", MR::value_of(lmp, STYLE, n, a, i));
        viscosity_set_ = true;
        return 2;
      }),
      K::custom("couette", [=](int n, char **a, int i) { return parse_couette(n, a, i); }),
      K::choice("vorticity", MR::into(&vort_), {{"half", 0.5}, {"paper", 1.0}}),
      K::choice("scheme", MR::into(&explicit_), {{"exponential", 0}, {"explicit", 1}})},
      false};
  MR::parse_keywords(lmp, STYLE, table, narg - 3, arg + 3);
  if (!viscosity_set_) MR_FAIL(lmp, "%s: keyword 'viscosity' is required", STYLE);
  if (!couette_set_) MR_FAIL(lmp, "%s: keyword 'couette' is required", STYLE);
  if (!eta_.is_variable() && !(eta_.value(lmp) > 0.0))
    MR_FAIL(lmp, "%s: viscosity must be > 0, got %s", STYLE, eta_.text());
  if (!walls_ && !zlo_.is_variable() && !zhi_.is_variable() && !(zlo_.value(lmp) < zhi_.value(lmp)))
    MR_FAIL(lmp, "%s: couette needs zlo < zhi, got zlo %g zhi %g", STYLE, zlo_.value(lmp),
            zhi_.value(lmp));

  MR::declare_vector(this, 6, true);
  restart_global = 1;
  restart_peratom = 1;
  for (int k = 0; k < 6; ++k) total_[k] = local_[k] = 0.0;
  total_done_ = true;
  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
}

FixMRFaxen::~FixMRFaxen()
{
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(saved_);
}

// couette zlo Z0 zhi Z1 vlo Vx Vy Vz vhi Vx Vy Vz, or couette walls LOWER UPPER (arg[iarg]:
// couette); returns the words taken
int FixMRFaxen::parse_couette(int narg, char **arg, int iarg)
{
  if (iarg + 1 < narg && strcmp(arg[iarg + 1], "walls") == 0) {
    // the planes and velocities of the two groups' centres of mass
    if (iarg + 3 >= narg)
      MR_FAIL(lmp, "%s: keyword 'couette walls' expects two group IDs (lower, upper)", STYLE);
    for (int w = 0; w < 2; ++w) {
      wall_group_[w] = group->find(arg[iarg + 2 + w]);
      if (wall_group_[w] < 0)
        MR_FAIL(lmp, "%s: couette walls: group '%s' does not exist", STYLE, arg[iarg + 2 + w]);
    }
    if (wall_group_[0] == wall_group_[1])
      MR_FAIL(lmp, "%s: couette walls: the lower and upper group are the same ('%s')", STYLE,
              arg[iarg + 2]);
    couette_set_ = walls_ = true;
    return 4;
  }
  static const char *const sub[4] = {"zlo", "zhi", "vlo", "vhi"};
  static const int nval[4] = {1, 1, 3, 3};
  int at = iarg + 1;
  for (int s = 0; s < 4; ++s) {
    if (at >= narg || strcmp(arg[at], sub[s]) != 0)
      MR_FAIL(lmp, "%s: keyword 'couette' expects 'zlo Z0 zhi Z1 vlo Vx Vy Vz vhi Vx Vy Vz', "
              "'%s' missing or out of order", STYLE, sub[s]);
    if (at + nval[s] >= narg)
      MR_FAIL(lmp, "%s: keyword 'couette' sub-keyword '%s' is missing its value(s)", STYLE,
              sub[s]);
    if (s == 0) zlo_.parse(lmp, STYLE, "zlo", arg[at + 1]);
    if (s == 1) zhi_.parse(lmp, STYLE, "zhi", arg[at + 1]);
    for (int k = 0; k < 3 && s >= 2; ++k) {
      if (s == 2) vlo_[k].parse(lmp, STYLE, VLO[k], arg[at + 1 + k]);
      else vhi_[k].parse(lmp, STYLE, VHI[k], arg[at + 1 + k]);
    }
    at += 1 + nval[s];
  }
  couette_set_ = true;
  return at - iarg;
}

int FixMRFaxen::setmask()
{
  return POST_FORCE;
}

void FixMRFaxen::init()
{
  MR::require_si_units(lmp, STYLE);
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    MR_FAIL(lmp, "%s requires per-atom radius, rmass, omega and torque "
            "(atom_style sphere or granular)", STYLE);
  eta_.init(lmp, STYLE, "viscosity");
  if (!walls_) {
    zlo_.init(lmp, STYLE, "zlo");
    zhi_.init(lmp, STYLE, "zhi");
    for (int k = 0; k < 3; ++k) {
      vlo_[k].init(lmp, STYLE, VLO[k]);
      vhi_[k].init(lmp, STYLE, VHI[k]);
    }
  }

  // The exponential scheme folds the forces already on a particle into the
  // step; forces added by later post_force fixes are not folded in.
  bool after = false;
  for (int ifix = 0; ifix < modify->nfix; ++ifix) {
    Fix *f = modify->fix[ifix];
    if (f == this) { after = true; continue; }
    if (after && !explicit_ && (modify->fmask[ifix] & POST_FORCE) && comm->me == 0 &&
        strncmp(f->style, "property/", 9) != 0)
      MR_WARN(lmp, "%s %s is followed by post_force fix %s (%s): define mr/faxen after all "
              "fixes that add forces, or its exponential scheme will not include their forces",
              STYLE, id, f->id, f->style);
  }
}

void FixMRFaxen::flow(MR::CouetteFlow &c, double &eta)
{
  eta = eta_.finite_value(lmp, STYLE, "viscosity");
  if (walls_) {
    wall_flow(c);
  } else {
    c.zlo = zlo_.finite_value(lmp, STYLE, "zlo");
    c.zhi = zhi_.finite_value(lmp, STYLE, "zhi");
    for (int k = 0; k < 3; ++k) {
      c.vlo[k] = vlo_[k].finite_value(lmp, STYLE, VLO[k]);
      c.vhi[k] = vhi_[k].finite_value(lmp, STYLE, VHI[k]);
    }
  }
  c.vort = vort_;
  // values may come from variables: say when
  const bigint step = update->ntimestep;
  if (!(eta > 0.0))
    MR_FAIL(lmp, "%s: viscosity must be > 0, got %g%s%s at step " BIGINT_FORMAT, STYLE, eta,
            eta_.is_variable() ? " from v_" : "", eta_.is_variable() ? eta_.text() : "", step);
  if (!(c.zlo < c.zhi))
    MR_FAIL(lmp, "%s: couette needs zlo < zhi, got zlo %g zhi %g at step " BIGINT_FORMAT, STYLE,
            c.zlo, c.zhi, step);
  if (c.vlo[2] != 0.0 || c.vhi[2] != 0.0)
    MR_FAIL(lmp, "%s: couette wall velocities must have z-component 0 (squeeze flow is not "
            "modelled), got vlo z %g vhi z %g at step " BIGINT_FORMAT, STYLE, c.vlo[2],
            c.vhi[2], step);
}

// The walls' centre-of-mass planes (z) and velocities in one pass and one reduction; the
// same sums, in the same order, as LIGGGHTS' xcm(g,z) and vcm(g,dim) (group.cpp), so a deck
// that passed those variables gets the same bits.
void FixMRFaxen::wall_flow(MR::CouetteFlow &c)
{
  const double *const *x = atom->x, *const *v = atom->v;
  const double *rmass = atom->rmass;
  const int *mask = atom->mask;
  const int bit[2] = {group->bitmask[wall_group_[0]], group->bitmask[wall_group_[1]]};
  double mass[2] = {0.0, 0.0}, mz[2] = {0.0, 0.0}, p[2][3] = {{0.0}};
  for (int i = 0; i < atom->nlocal; ++i)
    for (int w = 0; w < 2; ++w)
      if (mask[i] & bit[w]) {
        mass[w] += rmass[i];
        mz[w] += x[i][2] * rmass[i];
        for (int k = 0; k < 3; ++k) p[w][k] += v[i][k] * rmass[i];
      }
  double local[10] = {mass[0], mass[1], mz[0], mz[1], p[0][0], p[0][1], p[0][2],
                      p[1][0], p[1][1], p[1][2]}, all[10];
  MPI_Allreduce(local, all, 10, MPI_DOUBLE, MPI_SUM, world);
  if (!(all[0] > 0.0) || !(all[1] > 0.0))
    MR_FAIL(lmp, "%s: couette walls: group '%s' has no mass", STYLE,
            group->names[wall_group_[all[0] > 0.0 ? 1 : 0]]);
  c.zlo = all[2] / all[0];
  c.zhi = all[3] / all[1];
  for (int k = 0; k < 3; ++k) {
    c.vlo[k] = all[4 + k] / all[0];
    c.vhi[k] = all[7 + k] / all[1];
  }
}

FixMRFaxen *FixMRFaxen::find(LAMMPS *lmp, const char *style, const char *id)
{
  Modify *modify = lmp->modify;
  const int ifix = modify->find_fix(id);
  if (ifix < 0) MR_FAIL(lmp, "%s: fix ID '%s' does not exist", style, id);
  if (strcmp(modify->fix[ifix]->style, "mr/faxen") != 0)
    MR_FAIL(lmp, "%s: fix '%s' is a fix %s, not a fix mr/faxen", style, id,
            modify->fix[ifix]->style);
  return static_cast<FixMRFaxen *>(modify->fix[ifix]);
}

void FixMRFaxen::current_flow(MR::CouetteFlow &c, double &eta)
{
  if (flow_step_ != update->ntimestep) {
    // a variable of the flow that reads a compute of this flow (mr/stress, mr/stresslet)
    // would recurse without end
    if (in_flow_)
      MR_FAIL(lmp, "%s %s: its viscosity or couette values use a compute that reads this fix's "
              "flow (circular)", STYLE, id);
    in_flow_ = true;
    flow(flow_now_, eta_now_);
    in_flow_ = false;
    flow_step_ = update->ntimestep;
  }
  c = flow_now_;
  eta = eta_now_;
}

void FixMRFaxen::setup(int vflag)
{
  flow_step_ = -1;  // a new run: variables may have been redefined
  post_force(vflag);
  restore_forces();
}

// A run resumed from a restart recomputes the step's forces at setup with the full-step
// velocities, where the step itself used the half-step ones (velocity Verlet): the dashpots
// and the drag then differ, and the resumed trajectory leaves the uninterrupted one at once.
// The restart file holds the step's total force and torque (this fix adds the last forces):
// they replace the recomputed ones, so the first step of the resumed run is the same step.
void FixMRFaxen::restore_forces()
{
  if (saved_step_ < 0) return;
  const bool same_step = saved_step_ == update->ntimestep;
  saved_step_ = -1;
  if (!same_step) return;
  double **f = atom->f, **torque = atom->torque;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i)
    if ((mask[i] & groupbit) && saved_[i][0] == saved_[i][0])  // NaN: an atom made since
      for (int k = 0; k < 3; ++k) {
        f[i][k] = saved_[i][k];
        torque[i][k] = saved_[i][3 + k];
      }
}

void FixMRFaxen::post_force(int)
{
  MR::CouetteFlow c;
  double eta;
  flow_step_ = -1;  // the walls have moved since any earlier evaluation of this step
  current_flow(c, eta);
  double wf[3];
  c.omega(wf);

  double **x = atom->x, **v = atom->v, **f = atom->f;
  double **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;

  for (int k = 0; k < 6; ++k) local_[k] = 0.0;
  // coefficients of the last (R, m): recomputed only when they change (equal spheres)
  double Rc = -1.0, mc = -1.0, gt = 0.0, gr = 0.0, pt = 0.0, pr = 0.0;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double R = radius[i], m = rmass[i];
    if (R != Rc || m != mc) {
      Rc = R, mc = m;
      const double I = 0.4 * m * R * R;
      gt = MR::stokes_drag_coeff(eta, R);
      gr = MR::rotational_drag_coeff(eta, R);
      pt = explicit_ ? 0.0 : MR::etd_phi(gt * dt / m);
      pr = explicit_ ? 0.0 : MR::etd_phi(gr * dt / I);
    }
    double vf[3], F[3], T[3];
    c.velocity(x[i][2], vf);
    MR::faxen_drag_phi(pt, gt, v[i], vf, f[i], F);
    MR::faxen_drag_phi(pr, gr, omega[i], wf, torque[i], T);
    for (int k = 0; k < 3; ++k) {
      f[i][k] += F[k];
      torque[i][k] += T[k];
      local_[k] += F[k];
      local_[3 + k] += T[k];
    }
  }
  // summed over ranks only when asked for (LAMMPS' fix addforce pattern: every rank
  // calls compute_vector on the same step), not on every step
  total_done_ = false;
  if (!update->setupflag) contact_history_for_restart();
}

// LIGGGHTS' pair gran keeps the tangential contact history in its neighbour list and copies it
// to the atoms (fix contacthistory, what a restart file holds) only when the list is rebuilt,
// at the start of a step: a restart written at the end of the step (LIGGGHTS rebuilds the list
// on those steps) held the history without the step's own increment, and a resumed run's
// sticking contacts left the uninterrupted run at once (tau_bulk by 6e-4 of its largest value
// within 400 steps at friction 0.5). On a step that writes a restart (periodic, or the forced
// one of a SIGTERM: LIGGGHTS' request flags, which fix mr/signals sets for all ranks), the
// list's history is copied to the atoms after the forces, as the rebuild would copy it.
void FixMRFaxen::contact_history_for_restart()
{
  const bool forced = SignalHandler::request_write_restart || SignalHandler::request_quit;
  if (!forced && !output->restart_requested(update->ntimestep)) return;
  Fix *history = modify->find_fix_style_strict("contacthistory", 0);
  if (history) history->pre_exchange();
}

double FixMRFaxen::compute_vector(int n)
{
  if (!total_done_) {
    MPI_Allreduce(local_, total_, 6, MPI_DOUBLE, MPI_SUM, world);
    total_done_ = true;
  }
  return (n >= 0 && n < 6) ? total_[n] : 0.0;
}

// A self-describing record (mr_record.h); the older one, doubles {1 (its version), vorticity,
// explicit}, is still read.
void FixMRFaxen::write_restart(FILE *fp)
{
  MR::Record r;
  r.add("vorticity", vort_), r.add("explicit", explicit_ ? 1.0 : 0.0);
  MR::write_restart_record(lmp, fp, r);
}

void FixMRFaxen::restart(char *buf)
{
  const double *list = (const double *)buf;
  MR::Record r;
  // LIGGGHTS hands in the record without its size: the record ends itself
  if (MR::Record::is_record(buf)) {
    if (!r.parse(buf, (size_t)-1)) return;
  } else if ((int)list[0] == 1) {
    r.add("vorticity", list[1]), r.add("explicit", list[2]);
  } else {
    return;
  }
  const double vort = r.get("vorticity", vort_);
  const bool expl = r.get("explicit", explicit_ ? 1.0 : 0.0) != 0.0;
  if ((vort != vort_ || expl != explicit_) && comm->me == 0)
    MR_WARN(lmp, "%s %s: the restart file was written with vorticity %s, scheme %s; this input "
            "sets vorticity %s, scheme %s", STYLE, id, vort == 1.0 ? "paper" : "half",
            expl ? "explicit" : "exponential", vort_ == 1.0 ? "paper" : "half",
            explicit_ ? "explicit" : "exponential");
}

// ------------------------------------------------------------------ per-atom restart

namespace {
const int PERATOM = 8;  // count, step, force (3), torque (3)
}

void FixMRFaxen::grow_arrays(int nmax)
{
  memory->grow(saved_, nmax, 6, "mr/faxen:saved");
  for (int i = nsaved_; i < nmax; ++i)
    for (int k = 0; k < 6; ++k) saved_[i][k] = NAN;
  nsaved_ = nmax;
}

void FixMRFaxen::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < 6; ++k) saved_[j][k] = saved_[i][k];
}

int FixMRFaxen::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < 6; ++k) buf[k] = saved_[i][k];
  return 6;
}

int FixMRFaxen::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < 6; ++k) saved_[nlocal][k] = buf[k];
  return 6;
}

// the group's atoms only (the others need no force to resume): 8 values, or the count alone
int FixMRFaxen::pack_restart(int i, double *buf)
{
  if (!(atom->mask[i] & groupbit)) {
    buf[0] = 1;
    return 1;
  }
  buf[0] = PERATOM;
  buf[1] = (double)update->ntimestep;
  for (int k = 0; k < 3; ++k) {
    buf[2 + k] = atom->f[i][k];
    buf[5 + k] = atom->torque[i][k];
  }
  return PERATOM;
}

void FixMRFaxen::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; ++i) m += static_cast<int>(extra[nlocal][m]);
  if (static_cast<int>(extra[nlocal][m]) != PERATOM) return;  // none, or another layout
  saved_step_ = static_cast<bigint>(extra[nlocal][m + 1]);
  for (int k = 0; k < 6; ++k) saved_[nlocal][k] = extra[nlocal][m + 2 + k];
}

int FixMRFaxen::size_restart(int i)
{
  return (atom->mask[i] & groupbit) ? PERATOM : 1;
}

int FixMRFaxen::maxsize_restart()
{
  return PERATOM;
}

double FixMRFaxen::memory_usage()
{
  return (double)atom->nmax * 6 * sizeof(double);
}
