#include "mr_magnetize_settings.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <mpi.h>

#include "comm.h"
#include "domain.h"
#include "lammps.h"

#include "mr_args.h"
#include "mr_keywords.h"
#include "mr_record.h"

using namespace LAMMPS_NS;

namespace MR {

namespace {
// the older, version-numbered records (a version 1 file may hold 8 doubles: read alike)
const int N_V1 = 6, N_V2 = 16;
const char *const KINDS[4] = {"three_domain", "linear", "saturated", "table"};
const char *const MODES[2] = {"external", "local"};
const char *const SOLVERS[3] = {"jacobi", "anderson", "krylov"};
// the fields of the second group (the solve, the film, applied): a record without them (a
// version 1 one) is described and compared by model, mode and demag only
const char *const SECOND[10] = {"solver", "tolerance", "max_iter", "relax", "history",
                                "solve_every", "far_field", "zlo", "zhi", "applied"};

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

// The text of file `path`, read on rank 0 and broadcast; false on every rank if it cannot
// be read
bool read_shared_text(LAMMPS *lmp, const char *path, std::string &text)
{
  int len = -1;
  if (lmp->comm->me == 0) {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::ostringstream ss;
      ss << in.rdbuf();
      text = ss.str();
      len = (int)text.size();
    }
  }
  MPI_Bcast(&len, 1, MPI_INT, 0, lmp->world);
  if (len < 0) return false;
  text.resize(len);
  if (len > 0) MPI_Bcast(&text[0], len, MPI_CHAR, 0, lmp->world);
  return true;
}

// model three_domain [Ms MS] | linear CHI | saturated MS | table FILE; returns the words taken
int MagnetizeSettings::parse_model(LAMMPS *lmp, const char *style, int narg, char **arg,
                                   int iarg)
{
  const char *m = value_of(lmp, style, narg, arg, iarg);
  if (strcmp(m, "three_domain") == 0) {
    if (iarg + 2 < narg && strcmp(arg[iarg + 2], "Ms") == 0) {
      const double Ms = parse_number(lmp, style, "model three_domain Ms",
                                     value_of(lmp, style, narg, arg, iarg + 2));
      if (!(Ms > 0.0))
        MR_FAIL(lmp, "%s: model three_domain Ms needs Ms > 0 (A/m), got %g", style, Ms);
      curve = MagnetizationCurve::three_domain(Ms);
      return 4;
    }
    curve = MagnetizationCurve::three_domain();
    return 2;
  }
  if (strcmp(m, "linear") == 0) {
    const double chi = parse_number(lmp, style, "model linear",
                                    value_of(lmp, style, narg, arg, iarg, 2));
    if (!(chi >= 0.0)) MR_FAIL(lmp, "%s: model linear needs chi >= 0, got %g", style, chi);
    curve = MagnetizationCurve::linear(chi);
    return 3;
  }
  if (strcmp(m, "saturated") == 0) {
    const double Ms = parse_number(lmp, style, "model saturated",
                                   value_of(lmp, style, narg, arg, iarg, 2));
    if (!(Ms > 0.0)) MR_FAIL(lmp, "%s: model saturated needs Ms > 0, got %g", style, Ms);
    curve = MagnetizationCurve::saturated(Ms);
    return 3;
  }
  if (strcmp(m, "table") == 0) {
    const char *path = value_of(lmp, style, narg, arg, iarg, 2);
    std::string text, err;
    if (!read_shared_text(lmp, path, text))
      MR_FAIL(lmp, "%s: model table: cannot open file '%s'", style, path);
    CurveTable t;
    if (!t.parse(text, err)) MR_FAIL(lmp, "%s: model table '%s': %s", style, path, err.c_str());
    curve = MagnetizationCurve::tabulated(t);
    table_file = path;
    return 3;
  }
  MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'model' (three_domain, linear, saturated, "
          "table)", style, m);
}

// far_field none | slab zlo Z0 zhi Z1; returns the words taken
int MagnetizeSettings::parse_far_field(LAMMPS *lmp, const char *style, int narg, char **arg,
                                       int iarg)
{
  const char *m = value_of(lmp, style, narg, arg, iarg);
  if (strcmp(m, "none") == 0) {
    far_slab = false;
    return 2;
  }
  if (strcmp(m, "slab") != 0)
    MR_FAIL(lmp, "%s: unknown value '%s' of keyword 'far_field' (none, slab)", style, m);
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
  return 6;
}

// pole_faces none | zlo Z0 zhi Z1 mu_w MU (MU > 0 or inf); returns the words taken
int MagnetizeSettings::parse_pole_faces(LAMMPS *lmp, const char *style, int narg, char **arg,
                                        int iarg)
{
  const char *m = value_of(lmp, style, narg, arg, iarg);
  if (strcmp(m, "none") == 0) {
    faces.on = false;
    return 2;
  }
  char *const *w = arg + iarg + 1;  // zlo Z0 zhi Z1 mu_w MU
  if (iarg + 6 >= narg || strcmp(w[0], "zlo") != 0 || strcmp(w[2], "zhi") != 0 ||
      strcmp(w[4], "mu_w") != 0) {
    std::string got;  // the words there are (a short form like 'Z0 Z1' included)
    for (int k = 0; k < 6 && iarg + 1 + k < narg; ++k) got += (k ? " " : "") + std::string(w[k]);
    MR_FAIL(lmp, "%s: pole_faces needs 'zlo Z0 zhi Z1 mu_w MU' (or none), got '%s'", style,
            got.c_str());
  }
  faces.zlo = parse_number(lmp, style, "pole_faces zlo", w[1]);
  faces.zhi = parse_number(lmp, style, "pole_faces zhi", w[3]);
  if (!(faces.zhi > faces.zlo))
    MR_FAIL(lmp, "%s: pole_faces needs zlo < zhi, got zlo %g zhi %g", style, faces.zlo,
            faces.zhi);
  faces.mu_w = strcmp(w[5], "inf") == 0 ? HUGE_VAL : parse_number(lmp, style, "pole_faces mu_w", w[5]);
  if (!(faces.mu_w > 0.0))
    MR_FAIL(lmp, "%s: pole_faces mu_w must be > 0 (the faces' relative permeability) or inf, "
            "got %g", style, faces.mu_w);
  faces.on = true;
  return 7;
}

void MagnetizeSettings::parse(LAMMPS *lmp, const char *style, int narg, char **arg)
{
  typedef Keyword K;
  const double BIG = HUGE_VAL;
  const K every = K::integer("solve_every", into(&solve_every), 1, BIG, "must be >= 1");
  KeywordTable table = {{
      K::custom("model", [=](int n, char **a, int i) { return parse_model(lmp, style, n, a, i); }),
      K::choice("mode", into(&mode), {{"external", MODE_EXTERNAL}, {"local", MODE_LOCAL}}),
      K::choice("demag", into(&demag), {{"none", 0}, {"sphere", 1}}),
      K::real("tolerance", into(&tolerance), 0.0, true, BIG, false, "must be > 0"),
      K::integer("max_iter", into(&max_iter), 1, BIG, "must be >= 1"),
      K::choice("solver", into(&solver), {{"anderson", SOLVER_ANDERSON},
                                          {"jacobi", SOLVER_JACOBI},
                                          {"krylov", SOLVER_KRYLOV}}),
      K::custom("far_field",
                [=](int n, char **a, int i) { return parse_far_field(lmp, style, n, a, i); }),
      K::custom("pole_faces",
                [=](int n, char **a, int i) { return parse_pole_faces(lmp, style, n, a, i); }),
      K::choice("applied", into(&applied), {{"H", APPLIED_H}, {"B", APPLIED_B}}),
      K::integer("history", into(&history), 1, 50, "must be in 1..50"),
      every, every.as_alias("every"),  // every: the old name
      K::real("relax", into(&relax), 0.0, true, 1.0, false, "must be in (0,1]")},
      false};
  parse_keywords(lmp, style, table, narg, arg);
}

void MagnetizeSettings::check(LAMMPS *lmp, const char *style, const char *id, int nfixes,
                              Warned &warned) const
{
  if (!local() && applied == APPLIED_B)
    MR_FAIL(lmp, "%s: applied B needs mode local (in mode external no particle sees the "
            "film's field)", style);
  if (!local() && far_slab) MR_FAIL(lmp, "%s: far_field slab needs mode local", style);
  if (far_slab) check_film_box(lmp, style);
  if ((far_slab || (local() && solver == SOLVER_KRYLOV)) && nfixes > 1)
    MR_FAIL(lmp, "%s %s: far_field slab and solver krylov need a single mr/magnetize fix, "
            "found %d", style, id, nfixes);
  if (faces.on) check_pole_faces(lmp, style, nfixes);
  if (lmp->comm->me != 0) return;
  if (local() && !far_slab && applied == APPLIED_B && !warned.applied_B) {
    warned.applied_B = true;
    MR_WARN(lmp, "%s %s: applied B has no effect without far_field slab (the truncated sum "
            "has no film field)", style, id);
  }
  char unused[256];
  if (!local() && !warned.local_only && local_only_set(unused, sizeof(unused))) {
    warned.local_only = true;
    MR_WARN(lmp, "%s %s: %s set in mode external, where they have no effect (they set the "
            "local-field solve of mode local): use mode local, or leave them out", style, id,
            unused);
  }
}

// The combinations pole_faces refuses (doc/fix_mr_magnetize.md, "Pole faces")
void MagnetizeSettings::check_pole_faces(LAMMPS *lmp, const char *style, int nfixes) const
{
  // with ideal faces the film and its images are an infinite medium: the far term is the
  // cavity field Ms/3 (applied H) at every height; finite mu_w has no such closed form here
  if (far_slab && !std::isinf(faces.mu_w))
    MR_FAIL(lmp, "%s: pole_faces with far_field slab needs ideal faces (mu_w inf), got mu_w %g "
            "(the far field of the images' films with K^n is not modelled): use mu_w inf or "
            "far_field none", style, faces.mu_w);
  if (far_slab && applied == APPLIED_B)
    MR_FAIL(lmp, "%s: pole_faces with far_field slab needs applied H (between pole faces the "
            "imposed field is the macroscopic H in the gap; B outside the film is in the iron)",
            style);
  if (far_slab && (faces.zlo != zlo || faces.zhi != zhi))
    MR_FAIL(lmp, "%s: pole_faces and far_field slab need the same faces, got pole_faces zlo %g "
            "zhi %g and far_field slab zlo %g zhi %g", style, faces.zlo, faces.zhi, zlo, zhi);
  if (nfixes > 1)
    MR_FAIL(lmp, "%s: pole_faces needs a single mr/magnetize fix, found %d", style, nfixes);
  if (lmp->domain->zperiodic)
    MR_FAIL(lmp, "%s: pole_faces needs a box non-periodic in z (the faces are normal to z), "
            "got z periodic", style);
}

// The film of the derivation (doc/far_field.md) is laterally infinite: x periodic; y periodic
// (exact) or bounded by flat walls at the box's fixed y faces (a strip of width Ly: an
// approximation, the physical preset's cell); the faces normal to z.
void MagnetizeSettings::check_film_box(LAMMPS *lmp, const char *style) const
{
  const Domain *d = lmp->domain;
  if (!d->xperiodic)
    MR_FAIL(lmp, "%s: far_field slab needs a box periodic in x (a laterally infinite film; "
            "y periodic, or flat y walls as an approximation), got x non-periodic", style);
  if (!d->yperiodic && (d->boundary[1][0] != 1 || d->boundary[1][1] != 1))
    MR_FAIL(lmp, "%s: far_field slab needs y periodic or fixed (boundary f: flat y walls at the "
            "box faces), got y shrink-wrapped (the film's Ms needs its width, the box's Ly)",
            style);
  if (d->zperiodic)
    MR_FAIL(lmp, "%s: far_field slab needs a box non-periodic in z (the film's faces are "
            "normal to z), got z periodic", style);
}

// The keywords of the local-field solve set to other than their defaults ("solver krylov,
// tolerance 1e-08"): false if none is
bool MagnetizeSettings::local_only_set(char *buf, int n) const
{
  const MagnetizeSettings d;
  std::string s;
  char v[64];
  if (solver != d.solver) s += std::string(", solver ") + name_of(SOLVERS, 3, solver);
  if (tolerance != d.tolerance) snprintf(v, sizeof(v), ", tolerance %g", tolerance), s += v;
  if (max_iter != d.max_iter) snprintf(v, sizeof(v), ", max_iter %d", max_iter), s += v;
  if (relax != d.relax) snprintf(v, sizeof(v), ", relax %g", relax), s += v;
  if (history != d.history) snprintf(v, sizeof(v), ", history %d", history), s += v;
  if (solve_every != d.solve_every) snprintf(v, sizeof(v), ", solve_every %d", solve_every), s += v;
  snprintf(buf, n, "%s", s.empty() ? "" : s.c_str() + 2);
  return !s.empty();
}

void MagnetizeSettings::write(LAMMPS *lmp, FILE *fp, const Record &state) const
{
  Record r(state);
  r.add("model", curve.kind), r.add("chi", curve.chi), r.add("Ms", curve.Ms);
  r.add("mode", mode), r.add("demag", demag ? 1.0 : 0.0);
  r.add("solver", solver), r.add("tolerance", tolerance), r.add("max_iter", max_iter);
  r.add("relax", relax), r.add("history", history), r.add("solve_every", solve_every);
  r.add("far_field", far_slab ? 1.0 : 0.0), r.add("zlo", zlo), r.add("zhi", zhi);
  r.add("applied", applied);
  // model table: its point count and checksum (the record holds numbers only, not the file)
  r.add("table_points", table_points()), r.add("table_checksum", table_checksum());
  r.add("pole_faces", faces.on ? 1.0 : 0.0), r.add("pf_zlo", faces.zlo);
  r.add("pf_zhi", faces.zhi), r.add("pf_mu_w", faces.mu_w);
  write_restart_record(lmp, fp, r);
}

// The older records: doubles, list[0] their version (1: model, chi, Ms, mode, demag; 2: all)
bool MagnetizeSettings::read_versioned(const char *buf, bool &full)
{
  const double *list = (const double *)buf;
  const int version = (int)list[0];
  if (version != 1 && version != 2) return false;
  const char *const names[N_V2 - 1] = {"model", "chi", "Ms", "mode", "demag", "solver",
                                       "tolerance", "max_iter", "relax", "history",
                                       "solve_every", "far_field", "zlo", "zhi", "applied"};
  Record r;
  for (int k = 1; k < (version == 1 ? N_V1 : N_V2); ++k) r.add(names[k - 1], list[k]);
  full = from_record(r);
  return true;
}

bool MagnetizeSettings::read(const char *buf, bool &full)
{
  if (!Record::is_record(buf)) return read_versioned(buf, full);
  Record r;
  // LIGGGHTS hands in the record without its size: the record ends itself
  if (!r.parse(buf, (size_t)-1)) return false;
  full = from_record(r);
  return true;
}

// Fields the record does not hold keep their defaults; true if it holds the second group.
bool MagnetizeSettings::from_record(const Record &r)
{
  const int kind = (int)r.get("model", curve.kind);
  curve.kind = kind >= 0 && kind < 4 ? (CurveKind)kind : CURVE_THREE_DOMAIN;
  record_points = r.get("table_points", 0.0);
  record_checksum = r.get("table_checksum", 0.0);
  faces.on = r.get("pole_faces", faces.on) != 0.0;
  faces.zlo = r.get("pf_zlo", faces.zlo);
  faces.zhi = r.get("pf_zhi", faces.zhi);
  faces.mu_w = r.get("pf_mu_w", faces.mu_w);
  curve.chi = r.get("chi", curve.chi);
  curve.Ms = r.get("Ms", curve.Ms);
  if (curve.kind == CURVE_THREE_DOMAIN) curve = MagnetizationCurve::three_domain(curve.Ms);
  mode = (int)r.get("mode", mode) ? MODE_LOCAL : MODE_EXTERNAL;
  demag = r.get("demag", demag) != 0.0;
  solver = (int)r.get("solver", solver);
  tolerance = r.get("tolerance", tolerance);
  max_iter = (int)r.get("max_iter", max_iter);
  relax = r.get("relax", relax);
  history = (int)r.get("history", history);
  solve_every = (int)r.get("solve_every", solve_every);
  far_slab = r.get("far_field", far_slab) != 0.0;
  zlo = r.get("zlo", zlo);
  zhi = r.get("zhi", zhi);
  applied = (int)r.get("applied", applied) == APPLIED_B ? APPLIED_B : APPLIED_H;
  bool full = true;
  for (int k = 0; k < 10; ++k) full = full && r.has(SECOND[k]);
  return full;
}

void MagnetizeSettings::compare_with_restart(LAMMPS *lmp, const char *style, const char *id,
                                             const MagnetizeSettings &was, bool full) const
{
  bool same = was.curve.kind == curve.kind && was.curve.chi == curve.chi &&
              was.curve.Ms == curve.Ms && was.mode == mode && was.demag == demag &&
              was.table_points() == table_points() && was.table_checksum() == table_checksum();
  if (full)
    same = same && was.solver == solver && was.tolerance == tolerance &&
           was.max_iter == max_iter && was.relax == relax && was.history == history &&
           was.solve_every == solve_every && was.far_slab == far_slab &&
           (!far_slab || (was.zlo == zlo && was.zhi == zhi)) && was.applied == applied &&
           was.faces.on == faces.on && (!faces.on || (was.faces.zlo == faces.zlo &&
           was.faces.zhi == faces.zhi && was.faces.mu_w == faces.mu_w));
  if (same || lmp->comm->me != 0) return;
  char a[600], b[600];
  was.describe(a, sizeof(a), full);
  describe(b, sizeof(b), full);
  MR_WARN(lmp, "%s %s: the restart file was written with %s; this input sets %s. The moments "
            "continue under the new settings", style, id, a, b);
}

void MagnetizeSettings::describe(char *buf, int n, bool full) const
{
  int k;
  if (curve.kind == CURVE_TABLE)
    k = snprintf(buf, n, "model table %s(%.0f points, checksum %.0f), mode %s, demag %s",
                 table_file.empty() ? "" : (table_file + " ").c_str(), table_points(),
                 table_checksum(), name_of(MODES, 2, mode), demag ? "sphere" : "none");
  else
    k = snprintf(buf, n, "model %s (chi %g, Ms %g), mode %s, demag %s",
                 name_of(KINDS, 4, curve.kind), curve.chi, curve.Ms, name_of(MODES, 2, mode),
                 demag ? "sphere" : "none");
  if (!full || k < 0 || k >= n) return;
  k += snprintf(buf + k, n - k, ", solver %s, tolerance %g, max_iter %d, relax %g, "
                "history %d, solve_every %d, far_field ", name_of(SOLVERS, 3, solver),
                tolerance, max_iter, relax, history, solve_every);
  if (k < 0 || k >= n) return;
  if (far_slab) k += snprintf(buf + k, n - k, "slab zlo %g zhi %g", zlo, zhi);
  else k += snprintf(buf + k, n - k, "none");
  if (k < 0 || k >= n) return;
  k += snprintf(buf + k, n - k, ", applied %s", applied == APPLIED_B ? "B" : "H");
  if (k < 0 || k >= n) return;
  if (faces.on)  // (none is not named: the descriptions of before pole_faces stand)
    snprintf(buf + k, n - k, ", pole_faces zlo %g zhi %g mu_w %g", faces.zlo, faces.zhi,
             faces.mu_w);
}

}  // namespace MR
