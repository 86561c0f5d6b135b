#include "mr_magnetize_settings.h"

#include <cstring>

#include "comm.h"
#include "domain.h"
#include "lammps.h"

#include "mr_args.h"

using namespace LAMMPS_NS;

namespace MR {

namespace {
const int VERSION = 2;
const int N_V1 = 6, N_V2 = 16;  // doubles of a record (version 1 files may hold 8: read alike)
const char *const KINDS[3] = {"three_domain", "linear", "saturated"};
const char *const MODES[2] = {"external", "local"};
const char *const SOLVERS[3] = {"jacobi", "anderson", "krylov"};

const char *name_of(const char *const *names, int n, int k)
{
  return k >= 0 && k < n ? names[k] : "?";
}
}  // namespace

MagnetizeSettings::MagnetizeSettings()
    : mode(MODE_EXTERNAL), demag(false), tolerance(1e-6), max_iter(50), relax(0.5),
      solver(SOLVER_JACOBI), history(DEFAULT_HISTORY), solve_every(1), far_slab(false),
      zlo(0.0), zhi(0.0), applied(APPLIED_H)
{
}

void MagnetizeSettings::parse(LAMMPS *lmp, const char *style, int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "model") == 0) {
      const char *m = value_of(lmp, style, narg, arg, iarg);
      if (strcmp(m, "three_domain") == 0) {
        curve = MagnetizationCurve::three_domain();
        iarg += 2;
      } else if (strcmp(m, "linear") == 0) {
        const double chi = parse_number(lmp, style, "model linear",
                                        value_of(lmp, style, narg, arg, iarg, 2));
        if (!(chi >= 0.0)) MR_FAIL(lmp, "%s: model linear needs chi >= 0, got %g", style, chi);
        curve = MagnetizationCurve::linear(chi);
        iarg += 3;
      } else if (strcmp(m, "saturated") == 0) {
        const double Ms = parse_number(lmp, style, "model saturated",
                                       value_of(lmp, style, narg, arg, iarg, 2));
        if (!(Ms > 0.0)) MR_FAIL(lmp, "%s: model saturated needs Ms > 0, got %g", style, Ms);
        curve = MagnetizationCurve::saturated(Ms);
        iarg += 3;
      } else {
        MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'model' (three_domain, linear, saturated)",
                style, m);
      }
    } else if (strcmp(kw, "mode") == 0) {
      const char *m = value_of(lmp, style, narg, arg, iarg);
      if (strcmp(m, "external") == 0) mode = MODE_EXTERNAL;
      else if (strcmp(m, "local") == 0) mode = MODE_LOCAL;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'mode' (external, local)", style, m);
      iarg += 2;
    } else if (strcmp(kw, "demag") == 0) {
      const char *m = value_of(lmp, style, narg, arg, iarg);
      if (strcmp(m, "none") == 0) demag = false;
      else if (strcmp(m, "sphere") == 0) demag = true;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'demag' (none, sphere)", style, m);
      iarg += 2;
    } else if (strcmp(kw, "tolerance") == 0) {
      tolerance = parse_number(lmp, style, kw, value_of(lmp, style, narg, arg, iarg));
      if (!(tolerance > 0.0)) MR_FAIL(lmp, "%s: tolerance must be > 0, got %g", style, tolerance);
      iarg += 2;
    } else if (strcmp(kw, "max_iter") == 0) {
      max_iter = parse_int(lmp, style, kw, value_of(lmp, style, narg, arg, iarg));
      if (max_iter < 1) MR_FAIL(lmp, "%s: max_iter must be >= 1, got %d", style, max_iter);
      iarg += 2;
    } else if (strcmp(kw, "solver") == 0) {
      const char *m = value_of(lmp, style, narg, arg, iarg);
      if (strcmp(m, "anderson") == 0) solver = SOLVER_ANDERSON;
      else if (strcmp(m, "jacobi") == 0) solver = SOLVER_JACOBI;
      else if (strcmp(m, "krylov") == 0) solver = SOLVER_KRYLOV;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'solver' (anderson, jacobi, krylov)",
                   style, m);
      iarg += 2;
    } else if (strcmp(kw, "far_field") == 0) {
      const char *m = value_of(lmp, style, narg, arg, iarg);
      if (strcmp(m, "none") == 0) {
        far_slab = false;
        iarg += 2;
      } else if (strcmp(m, "slab") == 0) {
        const char *k1 = value_of(lmp, style, narg, arg, iarg, 2);
        const char *v1 = value_of(lmp, style, narg, arg, iarg, 3);
        const char *k2 = value_of(lmp, style, narg, arg, iarg, 4);
        const char *v2 = value_of(lmp, style, narg, arg, iarg, 5);
        if (strcmp(k1, "zlo") != 0 || strcmp(k2, "zhi") != 0)
          MR_FAIL(lmp, "%s: far_field slab needs 'zlo Z0 zhi Z1' (the film's faces), got "
                  "'%s %s %s %s'", style, k1, v1, k2, v2);
        zlo = parse_number(lmp, style, "far_field slab zlo", v1);
        zhi = parse_number(lmp, style, "far_field slab zhi", v2);
        if (!(zhi > zlo))
          MR_FAIL(lmp, "%s: far_field slab needs zlo < zhi, got zlo %g zhi %g", style, zlo, zhi);
        far_slab = true;
        iarg += 6;
      } else {
        MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'far_field' (none, slab)", style, m);
      }
    } else if (strcmp(kw, "applied") == 0) {
      const char *m = value_of(lmp, style, narg, arg, iarg);
      if (strcmp(m, "H") == 0) applied = APPLIED_H;
      else if (strcmp(m, "B") == 0) applied = APPLIED_B;
      else MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'applied' (H, B)", style, m);
      iarg += 2;
    } else if (strcmp(kw, "history") == 0) {
      history = parse_int(lmp, style, kw, value_of(lmp, style, narg, arg, iarg));
      if (history < 1 || history > 50)
        MR_FAIL(lmp, "%s: history must be in 1..50, got %d", style, history);
      iarg += 2;
    } else if (strcmp(kw, "solve_every") == 0 || strcmp(kw, "every") == 0) {  // every: old name
      solve_every = parse_int(lmp, style, kw, value_of(lmp, style, narg, arg, iarg));
      if (solve_every < 1) MR_FAIL(lmp, "%s: %s must be >= 1, got %d", style, kw, solve_every);
      iarg += 2;
    } else if (strcmp(kw, "relax") == 0) {
      relax = parse_number(lmp, style, kw, value_of(lmp, style, narg, arg, iarg));
      if (!(relax > 0.0 && relax <= 1.0))
        MR_FAIL(lmp, "%s: relax must be in (0,1], got %g", style, relax);
      iarg += 2;
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s'", style, kw);
    }
  }
}

void MagnetizeSettings::check(LAMMPS *lmp, const char *style, const char *id, int nfixes,
                              bool &warned) const
{
  if (!local() && applied == APPLIED_B)
    MR_FAIL(lmp, "%s: applied B needs mode local (in mode external no particle sees the "
            "film's field)", style);
  if (!local() && far_slab) MR_FAIL(lmp, "%s: far_field slab needs mode local", style);
  if (far_slab) {
    if (!lmp->domain->xperiodic)
      MR_FAIL(lmp, "%s: far_field slab needs a box periodic in x (a laterally infinite film; "
              "y periodic, or flat y walls as an approximation), got x non-periodic", style);
    if (lmp->domain->zperiodic)
      MR_FAIL(lmp, "%s: far_field slab needs a box non-periodic in z (the film's faces are "
              "normal to z), got z periodic", style);
  }
  if ((far_slab || (local() && solver == SOLVER_KRYLOV)) && nfixes > 1)
    MR_FAIL(lmp, "%s %s: far_field slab and solver krylov need a single mr/magnetize fix, "
            "found %d", style, id, nfixes);
  if (local() && !far_slab && applied == APPLIED_B && lmp->comm->me == 0 && !warned) {
    warned = true;
    MR_WARN(lmp, "%s %s: applied B has no effect without far_field slab (the truncated sum "
            "has no film field)", style, id);
  }
}

void MagnetizeSettings::write(LAMMPS *lmp, FILE *fp) const
{
  const double list[N_V2] = {(double)VERSION, (double)curve.kind, curve.chi, curve.Ms,
                             (double)mode, demag ? 1.0 : 0.0, (double)solver, tolerance,
                             (double)max_iter, relax, (double)history, (double)solve_every,
                             far_slab ? 1.0 : 0.0, zlo, zhi, (double)applied};
  write_restart_list(lmp, fp, list, N_V2);
}

int MagnetizeSettings::read(const double *list, int n)
{
  const int version = n >= 1 ? (int)list[0] : 0;
  if (!((version == 1 && n >= N_V1) || (version == VERSION && n >= N_V2))) return 0;
  const int kind = (int)list[1];
  curve.kind = kind >= 0 && kind < 3 ? (CurveKind)kind : CURVE_THREE_DOMAIN;
  curve.chi = list[2];
  curve.Ms = list[3];
  mode = (int)list[4] ? MODE_LOCAL : MODE_EXTERNAL;
  demag = list[5] != 0.0;
  if (version == 1) return version;
  solver = (int)list[6];
  tolerance = list[7];
  max_iter = (int)list[8];
  relax = list[9];
  history = (int)list[10];
  solve_every = (int)list[11];
  far_slab = list[12] != 0.0;
  zlo = list[13];
  zhi = list[14];
  applied = (int)list[15] == APPLIED_B ? APPLIED_B : APPLIED_H;
  return version;
}

void MagnetizeSettings::compare_with_restart(LAMMPS *lmp, const char *style, const char *id,
                                             const MagnetizeSettings &was, int version) const
{
  bool same = was.curve.kind == curve.kind && was.curve.chi == curve.chi &&
              was.curve.Ms == curve.Ms && was.mode == mode && was.demag == demag;
  if (version >= 2)
    same = same && was.solver == solver && was.tolerance == tolerance &&
           was.max_iter == max_iter && was.relax == relax && was.history == history &&
           was.solve_every == solve_every && was.far_slab == far_slab &&
           (!far_slab || (was.zlo == zlo && was.zhi == zhi)) && was.applied == applied;
  if (same || lmp->comm->me != 0) return;
  char a[400], b[400];
  was.describe(a, sizeof(a), version);
  describe(b, sizeof(b), version);
    MR_WARN(lmp, "%s %s: the restart file was written with %s; this input sets %s. The moments "
            "continue under the new settings", style, id, a, b);
}

void MagnetizeSettings::describe(char *buf, int n, int version) const
{
  int k = snprintf(buf, n, "model %s (chi %g, Ms %g), mode %s, demag %s",
                   name_of(KINDS, 3, curve.kind), curve.chi, curve.Ms, name_of(MODES, 2, mode),
                   demag ? "sphere" : "none");
  if (version < 2 || k < 0 || k >= n) return;
  k += snprintf(buf + k, n - k, ", solver %s, tolerance %g, max_iter %d, relax %g, "
                "history %d, solve_every %d, far_field ", name_of(SOLVERS, 3, solver),
                tolerance, max_iter, relax, history, solve_every);
  if (k < 0 || k >= n) return;
  if (far_slab) k += snprintf(buf + k, n - k, "slab zlo %g zhi %g", zlo, zhi);
  else k += snprintf(buf + k, n - k, "none");
  if (k < 0 || k >= n) return;
  snprintf(buf + k, n - k, ", applied %s", applied == APPLIED_B ? "B" : "H");
}

}  // namespace MR
