// pair mr/dipole, keyword near_field two_sphere (doc/pair_mr_dipole.md, "Near field"): the
// material check and the tables at init, and the correction of the close pairs added to the
// point-dipole forces of an evaluation. The kernel is mr_near_field.h; the class is
// pair_mr_dipole.{h,cpp}'s.
#include "pair_mr_dipole.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "neigh_list.h"

#include "fix_mr_magnetize.h"
#include "mr_args.h"
#include "mr_constants.h"
#include "mr_dipole.h"
#include "mr_two_sphere.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/dipole";
const char *const CURVE[3] = {"three_domain", "linear", "saturated"};
const int MAX_RADII = 8;  // distinct radii of the magnetic atoms: a table per pair of them
}

// The distinct radii of the atoms of the fixes mr/magnetize over all ranks, sorted; at most
// max_radii + 1 (more: the caller fails).
std::vector<double> PairMRDipole::near_field_radii(int max_radii) const
{
  std::vector<double> mine;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k)
    for (int i = 0; i < atom->nlocal; ++i)
      if (atom->mask[i] & fix_magnetize_[k]->state().groupbit) mine.push_back(atom->radius[i]);
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  if ((int)mine.size() > max_radii) mine.resize(max_radii + 1);  // enough to fail
  int n = (int)mine.size(), np = comm->nprocs;
  std::vector<int> counts(np), offs(np, 0);
  MPI_Allgather(&n, 1, MPI_INT, &counts[0], 1, MPI_INT, world);
  for (int r = 1; r < np; ++r) offs[r] = offs[r - 1] + counts[r - 1];
  std::vector<double> all(offs[np - 1] + counts[np - 1] + 1);
  MPI_Allgatherv(mine.empty() ? &all[0] : &mine[0], n, MPI_DOUBLE, &all[0], &counts[0],
                 &offs[0], MPI_DOUBLE, world);
  all.resize(offs[np - 1] + counts[np - 1]);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

// The material (every fix mr/magnetize model linear chi with demag sphere, one chi, one mode),
// the distinct radii of the magnetic atoms and a table per pair of them. The tables are kept
// while chi, mode, radii and range stay the same (a second run does not rebuild them).
void PairMRDipole::init_near_field()
{
  if (set_.near_range > set_.cutoff_factor - 2.0)
    MR_FAIL(lmp, "%s: near_range %g reaches beyond the cutoff (cutoff_factor %g: gaps up to "
            "cutoff_factor - 2 = %g (R_i+R_j)/2): use near_range <= %g or a larger cutoff_factor",
            STYLE, set_.near_range, set_.cutoff_factor, set_.cutoff_factor - 2.0,
            set_.cutoff_factor - 2.0);
  if (set_.near_field == MR::DipoleSettings::NEAR_TABLE) {
    init_near_table();
    return;
  }
  double chi = -1.0;
  int mode = -1;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k) {
    const FixMRMagnetize *fx = fix_magnetize_[k];
    const MR::MagnetizeSettings &s = fx->settings();
    if (s.curve.kind != MR::CURVE_LINEAR)
      MR_FAIL(lmp, "%s: near_field two_sphere needs fix mr/magnetize model linear chi with demag "
              "sphere (the exact two-sphere solution is for linear spheres); fix %s has model %s",
              STYLE, fx->id, CURVE[s.curve.kind >= 0 && s.curve.kind < 3 ? s.curve.kind : 0]);
    if (!s.demag)
      MR_FAIL(lmp, "%s: near_field two_sphere needs fix mr/magnetize model linear chi with demag "
              "sphere (relative permeability 1 + chi); fix %s has demag none", STYLE, fx->id);
    if ((chi >= 0.0 && s.curve.chi != chi) || (mode >= 0 && s.mode != mode))
      MR_FAIL(lmp, "%s: near_field two_sphere needs one material and one mode in every fix "
              "mr/magnetize; fix %s has chi %g mode %s, another chi %g mode %s", STYLE, fx->id,
              s.curve.chi, s.mode ? "local" : "external", chi, mode ? "local" : "external");
    chi = s.curve.chi, mode = s.mode;
  }
  const std::vector<double> all = near_field_radii(MAX_RADII);
  if ((int)all.size() > MAX_RADII)
    MR_FAIL(lmp, "%s: near_field two_sphere tabulates per pair of distinct radii, at most %d "
            "radii; the magnetic atoms have more (%g, %g, ...): use near_field none for a "
            "continuous size distribution", STYLE, MAX_RADII, all[0], all[1]);
  const bool mutual = mode == MR::MagnetizeSettings::MODE_LOCAL;
  if (all == near_radii_ && chi == near_chi_ && mutual == near_mutual_ && !near_tables_.empty() &&
      near_tables_[0].range() == set_.near_range)
    return;
  near_radii_ = all, near_chi_ = chi, near_mutual_ = mutual;
  near_tables_.clear();
  near_inv_alpha_.clear();
  if (chi <= 0.0) return;  // no moments, no correction
  for (size_t p = 0; p < all.size(); ++p)  // 1 / alpha: m = alpha H (linear, demag sphere)
    near_inv_alpha_.push_back(1.0 / (4.0 * MR::PI * all[p] * all[p] * all[p] * chi / (chi + 3.0)));
  const double t0 = MPI_Wtime();
  const int nr = (int)all.size();
  near_tables_.resize(nr * (nr + 1) / 2);
  for (int q = 0; q < nr; ++q)
    for (int p = 0; p <= q; ++p) {
      double bad = 0.0;
      if (!near_tables_[p + q * (q + 1) / 2].build(chi, all[p], all[q], set_.near_range, mutual,
                                                     1e-9, &bad))
        MR_FAIL(lmp, "%s: near_field two_sphere: the two-sphere series did not converge for chi "
                "%g, radii %g and %g m at gap %g (R_i+R_j)/2 (a defect: please report it)",
                STYLE, chi, all[p], all[q], bad);
    }
  if (comm->me == 0) {
    char line[256];
    snprintf(line, sizeof(line), "%s: near_field two_sphere: %d table(s) of %d gaps (chi %g, "
             "mode %s, near_range %g), built in %.2f s\n", STYLE, (int)near_tables_.size(),
             near_tables_[0].nodes(), chi, mutual ? "local" : "external", set_.near_range,
             MPI_Wtime() - t0);
    if (screen) fputs(line, screen);
    if (logfile) fputs(line, logfile);
  }
}

// near_field table FILE: the FE table read here by every rank (the same file; its errors on
// all ranks alike), checked against the material (every fix mr/magnetize with demag sphere,
// the table's curve, one curve and one mode in all) and the radii (one: the table is for
// equal spheres).
void PairMRDipole::init_near_table()
{
  const char *file = set_.near_file.c_str();
  if (set_.near_file.empty())
    MR_FAIL(lmp, "%s: near_field table has no file (a restart file does not keep it): give "
            "pair_style mr/dipole ... near_field table FILE again after read_restart", STYLE);
  if (near_fe_file_ != set_.near_file) {
    std::string err;
    near_fe_file_.clear();
    if (!near_fe_.read(file, &err))
      MR_FAIL(lmp, "%s: near_field table %s: %s", STYLE, file, err.c_str());
    near_fe_file_ = set_.near_file;
  }
  if (set_.near_range > near_fe_.max_gap())
    MR_FAIL(lmp, "%s: near_field table %s: near_range %g reaches beyond the table's largest gap "
            "%g R: use near_range <= %g", STYLE, file, set_.near_range, near_fe_.max_gap(),
            near_fe_.max_gap());
  const std::string &curve = near_fe_.curve();
  for (size_t k = 0; k < fix_magnetize_.size(); ++k) {
    const FixMRMagnetize *fx = fix_magnetize_[k];
    const MR::MagnetizeSettings &s = fx->settings(), &s0 = fix_magnetize_[0]->settings();
    if (s.mode != s0.mode || s.curve.kind != s0.curve.kind ||
        (s.curve.kind == MR::CURVE_LINEAR && s.curve.chi != s0.curve.chi) ||
        (s.curve.kind == MR::CURVE_THREE_DOMAIN && s.curve.td.Ms != s0.curve.td.Ms))
      MR_FAIL(lmp, "%s: near_field table needs one material and one mode in every fix "
              "mr/magnetize; fix %s has model %s chi %g mode %s, fix %s model %s chi %g mode %s",
              STYLE, fx->id, CURVE[s.curve.kind >= 0 && s.curve.kind < 3 ? s.curve.kind : 0],
              s.curve.chi, s.mode ? "local" : "external", fix_magnetize_[0]->id,
              CURVE[s0.curve.kind >= 0 && s0.curve.kind < 3 ? s0.curve.kind : 0], s0.curve.chi,
              s0.mode ? "local" : "external");
    if (!s.demag)
      MR_FAIL(lmp, "%s: near_field table needs fix mr/magnetize demag sphere (the table solves "
              "the full field of the spheres); fix %s has demag none", STYLE, fx->id);
    // the '# curve' line of mrpost.near_field_table: "three_domain (...)", "linear chi CHI (...)"
    char lin[64];
    snprintf(lin, sizeof(lin), "linear chi %g ", s.curve.chi);
    // the paper's curve at any Ms (model three_domain Ms): the same table in its units
    const bool td = s.curve.kind == MR::CURVE_THREE_DOMAIN &&
                    (curve + " ").compare(0, 13, "three_domain ") == 0;
    if (td) near_fe_.rescale_Ms(s.curve.td.Ms);
    const bool linear = s.curve.kind == MR::CURVE_LINEAR &&
                        (curve + " ").compare(0, strlen(lin), lin) == 0;
    if (!td && !linear)
      MR_FAIL(lmp, "%s: near_field table %s is for the curve %s (Ms %g A/m); fix %s has model "
              "%s: the table must be made for the fixes' material (doc/near_field_fe.md)", STYLE,
              file, curve.c_str(), near_fe_.Ms(), fx->id,
              CURVE[s.curve.kind >= 0 && s.curve.kind < 3 ? s.curve.kind : 0]);
  }
  const std::vector<double> all = near_field_radii(1);
  if (all.size() > 1)
    MR_FAIL(lmp, "%s: near_field table %s is for equal spheres; the magnetic atoms have radii "
            "%g and %g m: use near_field none or two_sphere (linear spheres)", STYLE, file,
            all[0], all[1]);
  near_radii_ = all;
  near_R_ = all.empty() ? 0.0 : all[0];
  near_mutual_ = !fix_magnetize_.empty() &&
                 fix_magnetize_[0]->settings().mode == MR::MagnetizeSettings::MODE_LOCAL;
  if (!fix_magnetize_.empty()) near_curve_ = fix_magnetize_[0]->settings().curve;
  near_tables_.clear();
  if (comm->me == 0) {
    char line[512];
    snprintf(line, sizeof(line), "%s: near_field table %s: %d gaps x %d fields (curve %s), "
             "mode %s, near_range %g\n", STYLE, file, near_fe_.gaps(), near_fe_.fields(),
             curve.c_str(), near_mutual_ ? "local" : "external", set_.near_range);
    if (screen) fputs(line, screen);
    if (logfile) fputs(line, logfile);
  }
}

int PairMRDipole::near_radius_index(double r) const
{
  const std::vector<double>::const_iterator it =
      std::lower_bound(near_radii_.begin(), near_radii_.end(), r);
  if (it == near_radii_.end() || *it != r)
    error->one(FLERR, "Pair mr/dipole: near_field two_sphere: a magnetic atom has a radius its "
               "tables (made at init from the radii present) do not hold: atoms inserted or "
               "grown during the run need near_field none");
  return (int)(it - near_radii_.begin());
}

// Per atom (owned and ghost), once per evaluation: the index of its radius among the tables'
// and H_k, the field that magnetized it: H_ext in mode external; in mode local the local
// field of the solve (applied, all neighbours, far field), for two_sphere m_k / alpha_k
// (alpha_k = 4 pi R_k^3 beta: m = alpha H for linear spheres with demag sphere), for table
// the inverse of the fix's curve and demag, MR::demag_field_of(|m_k| / V_k) along m_k (the
// moment lies along its local field at the solve's convergence).
void PairMRDipole::prepare_near_field()
{
  const int nall = atom->nlocal + atom->nghost;
  near_idx_.resize(nall > 0 ? nall : 1);
  near_H_.resize(3 * (size_t)(nall > 0 ? nall : 1));
  const bool one = near_radii_.size() == 1;
  if (set_.near_field == MR::DipoleSettings::NEAR_TABLE) {
    near_alpha_.resize(nall > 0 ? nall : 1);
    if (near_mutual_) near_hin_.resize(nall > 0 ? nall : 1);
    const int *mask = atom->mask;
    for (int k = 0; k < nall; ++k) {
      const double *xk = &xs_[4 * k], *mk = &ms_[4 * k];
      near_idx_[k] = -1;
      if (mk[3] == 0.0) continue;
      if (xk[3] != near_R_) near_radius_index(xk[3]);  // fails
      if (near_mutual_) {
        const double m = std::sqrt(mk[0] * mk[0] + mk[1] * mk[1] + mk[2] * mk[2]);
        if (!(m > 0.0)) continue;
        const double V = MR::FOUR_THIRDS_PI * near_R_ * near_R_ * near_R_;
        const double hin = MR::demag_internal_field(near_curve_, m / V);
        const double H = hin >= MR::HUGE_FIELD ? hin : hin + m / V / 3.0;
        near_hin_[k] = hin;
        near_idx_[k] = 0;
        for (int a = 0; a < 3; ++a) near_H_[3 * k + a] = H / m * mk[a];
        continue;
      }
      for (size_t f = 0; f < fix_magnetize_.size(); ++f) {
        const MR::MagneticState &st = fix_magnetize_[f]->state();
        if (!(mask[k] & st.groupbit)) continue;
        const double H = std::sqrt(st.H[0] * st.H[0] + st.H[1] * st.H[1] + st.H[2] * st.H[2]);
        if (!(H > 0.0)) break;
        near_idx_[k] = 0;
        for (int a = 0; a < 3; ++a) near_H_[3 * k + a] = st.H[a];
        near_alpha_[k] = std::sqrt(mk[0] * mk[0] + mk[1] * mk[1] + mk[2] * mk[2]) / H;
        break;
      }
    }
    return;
  }
  near_pairs_.resize(near_tables_.size());  // two_sphere: a batch per table
  for (int k = 0; k < nall; ++k) {
    const double *xk = &xs_[4 * k], *mk = &ms_[4 * k];
    if (mk[3] == 0.0 || near_tables_.empty()) {
      near_idx_[k] = -1;
      continue;
    }
    const int p = one && xk[3] == near_radii_[0] ? 0 : near_radius_index(xk[3]);
    near_idx_[k] = p;
    for (int a = 0; a < 3; ++a) near_H_[3 * k + a] = mk[a] * near_inv_alpha_[p];
  }
}

// The correction of the gathered partners of i (add_batch, LIGGGHTS' list: rows are atom
// indices, each pair once) closer than near_range (R_i + R_j)/2 in gap, into acc_ (forces
// only: linear isotropic spheres feel no torque about their centres; table: i's into near_fi_,
// which evaluate adds to i's row after all its point-dipole terms), with its virial and
// moment tallied as the point-dipole terms are. The field of the pair, without each other's
// part: the mean of H_k (prepare_near_field) less, in mode local, the partner's dipole field
// at k. two_sphere: the close pairs go into the batch of their table (near_pairs_), whose
// forces flush_near_field evaluates together, when full and at the end of the evaluation.
void PairMRDipole::add_near_field(int i, int n)
{
  typedef MR::DipoleFields B;
  const int p = near_idx_[i];
  if (p < 0) return;
  const double *dx = batch_.col(B::DX), *dy = batch_.col(B::DY), *dz = batch_.col(B::DZ);
  const double *sg = batch_.col(B::SIG), *mx = batch_.col(B::MX);
  const int *bj = batch_.rows();
  const double reach = 1.0 + 0.5 * set_.near_range;  // h < range abar: d < (R_i + R_j) reach
  const double *mi = &ms_[4 * i], *Hi = &near_H_[3 * i];
  const int nlocal = atom->nlocal;
  const bool one = near_tables_.size() == 1;
  // the near partners, compacted without branches (a quarter of the gathered ones in a dense
  // suspension: a branch per partner mispredicts); aligned moments (mode external) have the
  // column m.h, zero for an atom without moment, which the aligned gather keeps (mx is 1
  // elsewhere: the general gather keeps only atoms with a moment)
  if ((int)near_k_.size() < n + 1) near_k_.resize(n + 1);
  const int nn = MR::near_field_select(n, dx, dy, dz, sg, aligned_ ? mx : sg, reach * reach,
                                       &near_k_[0]);
  if (set_.near_field != MR::DipoleSettings::NEAR_TABLE) {  // two_sphere: into the batches
    typedef MR::NearPairs P;
    for (int kk = 0; kk < nn;) {  // runs of pairs of one batch (one table: all), no call inside
      const int q0 = near_idx_[bj[near_k_[kk]]];
      const int t = one ? 0 : (p <= q0 ? p + q0 * (q0 + 1) / 2 : q0 + p * (p + 1) / 2);
      MR::NearPairs &b = near_pairs_[t];
      if (b.n == P::CAP) flush_near_field(t);
      const int end = one ? std::min(nn, kk + P::CAP - b.n) : kk + 1;
      int m = b.n;
      double *__restrict__ c = b.col(0);
      int *__restrict__ bi = &b.i[0], *__restrict__ bjj = &b.j[0];
      for (; kk < end; ++kk, ++m) {
        const int k = near_k_[kk], j = bj[k];
        const double *Hj = &near_H_[3 * j];
        bi[m] = i, bjj[m] = j;
        c[P::DX * P::CAP + m] = dx[k], c[P::DY * P::CAP + m] = dy[k];
        c[P::DZ * P::CAP + m] = dz[k], c[P::SIG * P::CAP + m] = sg[k];
        c[P::HX * P::CAP + m] = 0.5 * (Hi[0] + Hj[0]);
        c[P::HY * P::CAP + m] = 0.5 * (Hi[1] + Hj[1]);
        c[P::HZ * P::CAP + m] = 0.5 * (Hi[2] + Hj[2]);
        if (!near_mutual_) continue;  // mode local: m_i + m_j (a load less in mode external)
        const double *mj = &ms_[4 * j];
        c[P::MSX * P::CAP + m] = mi[0] + mj[0], c[P::MSY * P::CAP + m] = mi[1] + mj[1];
        c[P::MSZ * P::CAP + m] = mi[2] + mj[2];
      }
      b.n = m;
    }
    return;
  }
  for (int kk = 0; kk < nn; ++kk) {  // near_field table
    const int k = near_k_[kk], j = bj[k];
    const int q = near_idx_[j];
    if (q < 0) continue;
    const double del[3] = {dx[k], dy[k], dz[k]}, sig = sg[k];
    const double r2 = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
    const double r = std::sqrt(r2);
    // sphere 1 of the table has the smaller radius index; e from sphere 1 to sphere 2
    const bool i_first = p <= q;
    const double *Hj = &near_H_[3 * j];
    double H[3] = {0.5 * (Hi[0] + Hj[0]), 0.5 * (Hi[1] + Hj[1]), 0.5 * (Hi[2] + Hj[2])};
    if (near_mutual_) {  // less half of j's field at i and of i's at j (the local solve's guard)
      // MR::add_dipole_H of each: the same e (up to a sign that cancels) and distance, so
      // their sum is the field of m_i + m_j
      const double *mj = &ms_[4 * j];
      const double reval = r > sig ? r : sig;
      const double pre = 0.5 / (4.0 * MR::PI * reval * reval * reval);
      const double ms[3] = {mi[0] + mj[0], mi[1] + mj[1], mi[2] + mj[2]};
      const double me = 3.0 * (ms[0] * del[0] + ms[1] * del[1] + ms[2] * del[2]) / r2;
      for (int a = 0; a < 3; ++a) H[a] -= pre * (me * del[a] - ms[a]);
    }
    const double s = i_first ? -1.0 / r : 1.0 / r;  // e = (x_2 - x_1) / r; F2 on sphere 2
    const double e[3] = {s * del[0], s * del[1], s * del[2]};
    MR::PairCoefficients c;
    if (!near_table_correction(i, j, r, H, e, c)) continue;
    double F[3];
    MR::two_sphere_force(c.Fa, c.Ft, c.X, e, H, F);
    if (i_first) F[0] = -F[0], F[1] = -F[1], F[2] = -F[2];  // the force on i
    add_near_pair(i, j, F, del, nlocal, true);  // i's share after its point dipoles'
  }
}

// The batch of table t (all if t < 0) through the kernel (NearFieldTable::forces: the force on
// i of each pair), into the accumulators, emptied.
void PairMRDipole::flush_near_field(int t)
{
  typedef MR::NearPairs P;
  const int nlocal = atom->nlocal;
  for (int u = t < 0 ? 0 : t; u < (t < 0 ? (int)near_pairs_.size() : t + 1); ++u) {
    MR::NearPairs &b = near_pairs_[u];
    if (!b.n) continue;
    near_tables_[u].forces(b, near_mutual_);
    const double *dx = b.col(P::DX), *dy = b.col(P::DY), *dz = b.col(P::DZ);
    const double *Fx = b.col(P::FX), *Fy = b.col(P::FY), *Fz = b.col(P::FZ);
    for (int k = 0; k < b.n; ++k) {
      const double F[3] = {Fx[k], Fy[k], Fz[k]}, del[3] = {dx[k], dy[k], dz[k]};
      add_near_pair(b.i[k], b.j[k], F, del, nlocal, false);
    }
    b.n = 0;
  }
}

// F (the force on i of the pair i, j; del = x_i - x_j) into the accumulators, with its virial
// and moment; i_later: i's share into near_fi_, which evaluate adds to i's row after all its
// point-dipole terms (the order of i's sums as before the batched loop)
void PairMRDipole::add_near_pair(int i, int j, const double *F, const double *del, int nlocal,
                                 bool i_later)
{
  double *aj6 = &acc_[6 * j];
  if (i_later) {
    near_fi_.push_back(F[0]), near_fi_.push_back(F[1]), near_fi_.push_back(F[2]);
  } else {
    double *ai6 = &acc_[6 * i];
    ai6[0] += F[0], ai6[1] += F[1], ai6[2] += F[2];
  }
  aj6[0] -= F[0], aj6[1] -= F[1], aj6[2] -= F[2];
  if (!evflag) return;
  ev_tally_xyz(i, j, nlocal, 1, 0.0, 0.0, F[0], F[1], F[2], del[0], del[1], del[2]);
  if (vflag_global && moment_wanted_) {
    pvector[0] += del[1] * F[2] - del[2] * F[1];
    pvector[1] += del[2] * F[0] - del[0] * F[2];
    pvector[2] += del[0] * F[1] - del[1] * F[0];
  }
}

// The sphere and its image in an ideal face (K = 1, H tangential to the face 0 on it) in a
// field normal to the face are the two-sphere problem of the mirror pair along its line of
// centres (the field of the pair is symmetric about the mid plane, which is the face): the
// table's F_a at the pair's gap and the pair's field without the image's part (mode local:
// the atom's local field less the image's dipole field at it), less the model's (as
// add_near_field). The field's tangential part keeps the point-dipole image (not a two-sphere
// problem: the image's tangential moment is reversed).
double PairMRDipole::near_face_force(int i, double s, double n_z) const
{
  if (set_.near_field != MR::DipoleSettings::NEAR_TABLE || i >= (int)near_idx_.size() ||
      near_idx_[i] < 0)
    return 0.0;
  const double R = near_R_, d = 2.0 * s;
  double Hn = near_H_[3 * i + 2];
  if (near_mutual_) {  // less the image's field at i: m_img,z = m_z on the normal, 2 m_z pre
    const double reval = d > 2.0 * R ? d : 2.0 * R;
    Hn -= 2.0 * ms_[4 * i + 2] / (4.0 * MR::PI * reval * reval * reval);
  }
  const double H = std::fabs(Hn);
  if (!(H > 0.0)) return 0.0;
  const double Hv[3] = {0.0, 0.0, H}, e[3] = {0.0, 0.0, 1.0};  // along the pair's line
  MR::PairCoefficients c;
  if (!near_table_correction(i, i, d, Hv, e, c)) return 0.0;
  // F on the sphere (sphere 2 of the pair, e from the image to it: n) = w (Fa - Fa_model) Hn^2
  return c.Fa * H * H * n_z;
}

// near_field table's correction of the equal pair i, j (j = i: a sphere and its pole-face
// image) at centre distance r in the pair's field H, e the unit vector along the line of
// centres: w [F_table - F_model], F_model the isolated pair's point dipoles in H (mode
// external: the moments |m_k| / |H| H; mode local: the two mutually induced dipoles of the
// fixes' curve), taken at the table's clamped gap too (contact and overlap get the
// correction of the smallest gap, bounded, as two_sphere's). false beyond near_range.
bool PairMRDipole::near_table_correction(int i, int j, double r, const double *H,
                                         const double *e, MR::PairCoefficients &c) const
{
  const double g = (r - 2.0 * near_R_) / near_R_;
  const double w = MR::near_field_taper(g, set_.near_range);
  if (w == 0.0) return false;
  const double H2 = H[0] * H[0] + H[1] * H[1] + H[2] * H[2];
  c = near_fe_.coefficients(near_R_, g, std::sqrt(H2));
  const double dm = std::max(r, (2.0 + near_fe_.min_gap()) * near_R_);
  MR::PairCoefficients m;
  if (!near_mutual_) {
    m = MR::point_dipole_pair(near_alpha_[i], near_alpha_[j], dm, false);
  } else {
    const double hp = H[0] * e[0] + H[1] * e[1] + H[2] * e[2];
    const double ht = std::sqrt(std::max(H2 - hp * hp, 0.0));
    const double h0 = 0.5 * (near_hin_[i] + near_hin_[j]);  // the pair's own: a start
    if (!MR::mutual_pair_coefficients(near_curve_, near_R_, dm, std::fabs(hp), ht, &m, h0)) {
      char msg[256];
      snprintf(msg, sizeof(msg), "%s: near_field table: the mutual point dipoles of %s at "
               "gap %g R in the field %g A/m along, %g across did not converge (a defect: "
               "please report it)", STYLE, i == j ? "a sphere and its pole-face image" :
               "the pair", g, hp, ht);
      error->one(FLERR, msg);
    }
  }
  c.Fa = w * (c.Fa - m.Fa), c.Ft = w * (c.Ft - m.Ft), c.X = w * (c.X - m.X);
  return true;
}
