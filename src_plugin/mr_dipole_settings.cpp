#include "mr_dipole_settings.h"

#include <cstring>
#include <map>

#include "comm.h"
#include "error.h"
#include "lammps.h"

#include "mr_args.h"

using namespace LAMMPS_NS;

namespace MR {

namespace {
// read from a restart file, per LAMMPS instance, until compared
std::map<const LAMMPS *, DipoleSettings> from_restart;
const char *const HALO[3] = {"auto", "yes", "no"};
}

void DipoleSettings::parse(LAMMPS *lmp, const char *style, int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "cutoff_factor") != 0 && strcmp(kw, "torque") != 0 &&
        strcmp(kw, "every") != 0 && strcmp(kw, "halo") != 0 && strcmp(kw, "halo_stats") != 0)
      MR_FAIL(lmp, "%s: unknown keyword '%s' (cutoff_factor, torque, every, halo, halo_stats)",
              style, kw);
    const char *v = value_of(lmp, style, narg, arg, iarg);
    if (strcmp(kw, "cutoff_factor") == 0) {
      cutoff_factor = parse_number(lmp, style, kw, v);
      if (!(cutoff_factor > 2.0))
        MR_FAIL(lmp, "%s: cutoff_factor must be > 2 (the cutoff is cutoff_factor (R_i+R_j)/2, "
                "so 2 or less lies inside contact), got %g", style, cutoff_factor);
    } else if (strcmp(kw, "torque") == 0) {
      torque = parse_yes_no(lmp, style, kw, v);
    } else if (strcmp(kw, "every") == 0) {
      every = parse_int(lmp, style, kw, v);
      if (every < 1) MR_FAIL(lmp, "%s: every must be >= 1, got %d", style, every);
    } else if (strcmp(kw, "halo_stats") == 0) {
      halo_stats = parse_yes_no(lmp, style, kw, v);
    } else {  // halo
      if (strcmp(v, "auto") == 0) halo = HALO_AUTO;
      else if (strcmp(v, "yes") == 0) halo = HALO_YES;
      else if (strcmp(v, "no") == 0) halo = HALO_NO;
      else MR_FAIL(lmp, "%s: halo must be auto, yes or no, got '%s'", style, v);
    }
    iarg += 2;
  }
}

void DipoleSettings::write(FILE *fp) const
{
  const int t = torque ? 1 : 0;
  fwrite(&cutoff_factor, sizeof(double), 1, fp);
  fwrite(&t, sizeof(int), 1, fp);
  fwrite(&every, sizeof(int), 1, fp);
  fwrite(&halo, sizeof(int), 1, fp);
}

void DipoleSettings::read(LAMMPS *lmp, const char *style, FILE *fp)
{
  int v[3] = {1, 1, HALO_AUTO};
  if (lmp->comm->me == 0 &&
      (fread(&cutoff_factor, sizeof(double), 1, fp) != 1 || fread(v, sizeof(int), 3, fp) != 3))
    lmp->error->one(FLERR, "Pair mr/dipole: truncated restart file");  // rank 0 only
  MPI_Bcast(&cutoff_factor, 1, MPI_DOUBLE, 0, lmp->world);
  MPI_Bcast(v, 3, MPI_INT, 0, lmp->world);
  torque = v[0] != 0, every = v[1], halo = v[2];
  from_restart[lmp] = *this;
}

void DipoleSettings::compare_with_restart(LAMMPS *lmp, const char *style) const
{
  std::map<const LAMMPS *, DipoleSettings>::iterator it = from_restart.find(lmp);
  if (it == from_restart.end()) return;
  const DipoleSettings was = it->second;
  from_restart.erase(it);
  if (lmp->comm->me != 0 || (was.cutoff_factor == cutoff_factor && was.torque == torque &&
                             was.every == every && was.halo == halo))
    return;
  char a[128], b[128];
  was.describe(a, sizeof(a));
  describe(b, sizeof(b));
  MR_WARN(lmp, "%s: the restart file was written with %s; this input sets %s", style, a, b);
}

// The own halo needs no long-range ghosts, which a local-field solve does; auto
// takes it where the per-step ghost traffic is not paid for by an evaluation every step.
bool DipoleSettings::own_halo(LAMMPS *lmp, const char *style, bool local, bool triclinic) const
{
  if (halo == HALO_YES && local)
    MR_FAIL(lmp, "%s: halo yes cannot serve fix mr/magnetize mode local (its local field needs "
            "LIGGGHTS' ghost atoms out to the cutoff): use halo no or auto", style);
  if (halo == HALO_YES && triclinic)
    MR_FAIL(lmp, "%s: halo yes needs an orthogonal box: use halo no or auto", style);
  return halo == HALO_YES || (halo == HALO_AUTO && every > 1 && !local && !triclinic);
}

void DipoleSettings::describe(char *buf, int n) const
{
  snprintf(buf, n, "cutoff_factor %g torque %s every %d halo %s", cutoff_factor,
           torque ? "yes" : "no", every, HALO[halo >= 0 && halo < 3 ? halo : 0]);
}

}  // namespace MR
