#include "pair_mr_dipole.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"

#include "fix_mr_magnetize.h"
#include "mr_args.h"
#include "mr_pair_tables.h"
#include "mr_links.h"
#include "mr_reach.h"
#include "mr_register.h"
#include "compute_mr_pair.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/dipole";
}

PairMRDipole::PairMRDipole(LAMMPS *lmp)
    : Pair(lmp), halo_(false), last_eval_(-1), saved_eng_(0.0), fix_moment_(0), own_newton_(false),
      aligned_(false), comm_eatom_(false), comm_vatom_(false), moment_wanted_(false),
      near_chi_(0.0), near_mutual_(false), near_R_(0.0), hbuilt_(-1)
{
  single_enable = 0;
  restartinfo = 1;
  comm_reverse = comm_reverse_off = 13;  // force, torque, and per-atom energy/virial
  one_coeff = 1;
  // the virial is tallied per pair: with the own halo the forces on the atoms
  // of other ranks' images are not stored, so f.r would miss them
  no_virial_fdotr_compute = 1;
  // the moment of the pair forces, sum over pairs of (x_i - x_j) x F_i (this rank's share;
  // compute mr/pair sums it): the antisymmetric part of the virial, which the symmetric
  // virial[6] cannot hold. Tallied with the virial (on the steps it is asked for) where a
  // compute mr/pair registered (register_reader).
  nextra = 3;
  pvector = new double[nextra];
  for (int k = 0; k < nextra; ++k) pvector[k] = 0.0;
}

PairMRDipole::~PairMRDipole()
{
  delete[] pvector;
  MR::free_pair_tables(lmp, this);
}

void PairMRDipole::settings(int narg, char **arg)
{
  set_.parse(lmp, STYLE, narg, arg);
}

void PairMRDipole::coeff(int narg, char **arg)
{
  if (narg != 2)
    MR_FAIL(lmp, "%s: pair_coeff takes no parameters ('pair_coeff * *'), got %d extra ('%s'%s); "
            "the magnetic atoms are the groups of fix mr/magnetize", STYLE, narg - 2,
            narg > 2 ? arg[2] : "", narg > 3 ? " ..." : "");
  MR::set_coeff_pairs(lmp, this, arg);
}

void PairMRDipole::init_style()
{
  MR::require_si_units(lmp, STYLE);
  // the moment's own loop costs ~7 % of the pair where the virial is asked for every step:
  // only where a compute mr/pair that registered with this pair still exists
  moment_wanted_ = registered_reader();
  int ninstances = 0;
  MR::dipole_pair(lmp, &ninstances);
  if (ninstances > 1)
    MR_FAIL(lmp, "%s: pair_style hybrid holds %d mr/dipole sub-styles; each would add the whole "
            "dipole force of every magnetic pair (the force would be %d times too large): use "
            "one mr/dipole", STYLE, ninstances, ninstances);
  if (!atom->radius_flag)
    MR_FAIL(lmp, "%s requires per-atom radius (atom_style sphere or granular)", STYLE);
  if (set_.torque && !atom->torque_flag)
    MR_FAIL(lmp, "%s with torque yes requires per-atom torque (atom_style sphere or granular), "
            "or use torque no", STYLE);

  fix_magnetize_ = MR::magnetize_fixes(lmp);
  if (fix_magnetize_.empty())
    MR_FAIL(lmp, "%s requires a fix mr/magnetize (it sets the moments)", STYLE);
  fix_moment_ = static_cast<FixPropertyAtom *>(modify->find_fix_property(
      FixMRMagnetize::MOMENT_PROPERTY, "property/atom", "vector", 3, 0, force->pair_style));

  bool local = false;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k)
    local = local || fix_magnetize_[k]->state().local;
  halo_ = set_.own_halo(lmp, STYLE, local, domain->triclinic != 0);

  // Each pair once: with newton off (required by the granular pair) the list is
  // still a newton-on one and the ghost halves come home by reverse_comm_pair.
  own_newton_ = false;
  hbuilt_ = -1;
  if (!halo_) {
    const int irequest = neighbor->request(this);
    own_newton_ = !force->newton_pair;
    if (own_newton_) neighbor->requests[irequest]->newton = 1;
  }
  set_type_radii();
  if (set_.near_field != MR::DipoleSettings::NEAR_NONE) init_near_field();
  check_cutoff_bound();
  publish_ghost_need();

  set_.compare_with_restart(lmp, STYLE);
}

// LIGGGHTS' granular communication (Comm::setup, Comm::decide in comm_I.h) sends as ghosts
// only the atoms within cutghost/2 + skin/2 + r_i of a subdomain face: enough for contacts,
// not for partners out to rc = cutoff_factor R_max >> 2 R. A ghost cutoff of 2 rc + skin makes
// that slab rc + skin + r_i: every partner within the neighbor cutoff of a face is a ghost, on
// every side (newton on and off). Raised to it (comm->cutghostuser, as the granular and
// lubrication pairs do), never lowered: a later run with a shorter reach keeps the wider
// shell. With the own halo (keyword halo) contact-range ghosts suffice.
void PairMRDipole::publish_ghost_need()
{
  if (halo_) return;
  const double need = 2.0 * max_cutoff() + neighbor->skin;
  if (comm->cutghostuser < need) comm->cutghostuser = need;
}

// compute mr/pair registers (register_reader) where it finds this pair, at its definition and
// at each init; a registration counts while its compute exists.
void PairMRDipole::register_reader(const char *compute_id)
{
  moment_wanted_ = true;
  for (size_t k = 0; k < readers_.size(); ++k)
    if (readers_[k] == compute_id) return;
  readers_.push_back(compute_id);
}

bool PairMRDipole::registered_reader()
{
  std::vector<std::string> live;
  for (size_t k = 0; k < readers_.size(); ++k) {
    const int c = modify->find_compute(readers_[k].c_str());
    if (c >= 0 && dynamic_cast<ComputeMRPair *>(modify->compute[c])) live.push_back(readers_[k]);
  }
  readers_.swap(live);
  return !readers_.empty();
}

// A cutoff many box lengths long multiplies the periodic images of every atom (own
// halo) or LIGGGHTS' ghosts: refused here, with the numbers, before memory runs out.
void PairMRDipole::check_cutoff_bound()
{
  const double rc = max_cutoff(), skin = neighbor->skin;
  const double images = MR::image_bound(rc, skin, domain->prd, domain->periodicity);
  // per rank (the staged halo and LIGGGHTS' ghosts hold a rank's share, not all atoms)
  const double entries = images * (double)atom->natoms / comm->nprocs;
  if (images > MR::HALO_MAX_IMAGES || entries > MR::HALO_MAX_ENTRIES)
    MR_FAIL(lmp, "%s: cutoff %g m (cutoff_factor %g x largest radius %g m) plus skin %g m reaches "
            "up to %.4g periodic images of each atom in the %g x %g x %g m box (%.4g entries per "
            "rank for %.0f atoms); the bound is %g images and %g entries (doc/pair_mr_dipole.md): use a "
            "smaller cutoff_factor", STYLE, rc, set_.cutoff_factor, rc / set_.cutoff_factor, skin,
            images, domain->prd[0], domain->prd[1], domain->prd[2], entries,
            (double)atom->natoms, MR::HALO_MAX_IMAGES, MR::HALO_MAX_ENTRIES);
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
  return MR::dipole_reach(set_.cutoff_factor, r, r);  // cutoff_factor r
}

double PairMRDipole::init_one(int i, int j)
{
  // own halo: LIGGGHTS' lists and ghost shell need reach no farther than contact
  if (halo_) return maxrad_[i] + maxrad_[j];
  return MR::dipole_reach(set_.cutoff_factor, maxrad_[i], maxrad_[j]);
}


// `every k`: a full evaluation is due at the first step of a run, on every
// reneighboring (atom indices change), when any moment changed, when per-atom
// energy/virial is asked for, and k steps after the last one.
bool PairMRDipole::evaluation_due() const
{
  if (set_.every <= 1 || update->setupflag || neighbor->ago == 0) return true;
  if (comm_eatom_ || comm_vatom_) return true;
  if (update->ntimestep - last_eval_ >= set_.every) return true;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k)
    if (fix_magnetize_[k]->state().moments_step > last_eval_) return true;
  return false;
}

void PairMRDipole::compute(int eflag, int vflag)
{
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;

  if (neighbor->ago == 0) MR::check_radii_not_grown(lmp, STYLE, maxrad_);
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  // atoms whose share is added here: all (LIGGGHTS reverse-communicates ghost
  // forces itself with newton on) or the owned ones (after our own reverse comm)
  const int nadd = (force->newton_pair && !halo_) ? nall : nlocal;

  // per-atom energy/virial this step (eflag_atom/vflag_atom are only set by ev_setup)
  comm_eatom_ = evflag && eflag_atom;
  comm_vatom_ = evflag && vflag_atom;
  if (evaluation_due()) {
    // every k: the replayed steps report the energy, virial and pvector of this
    // evaluation, so it tallies them also where this step does not ask for them (pvector
    // then holds them until the next evaluation)
    if (set_.every > 1 && !(evflag && eflag_global && vflag_global))
      ev_setup(eflag | 1, vflag % 4 ? vflag : vflag | 1);
    if (evflag && vflag_global)
      for (int k = 0; k < nextra; ++k) pvector[k] = 0.0;
    acc_.assign(6 * (size_t)(halo_ ? nlocal + 1 : nall), 0.0);
    if (own_newton_) {  // ghost entries of eatom/vatom are not cleared with newton off
      for (int i = nlocal; i < nall && comm_eatom_; ++i) eatom[i] = 0.0;
      for (int i = nlocal; i < nall && comm_vatom_; ++i)
        for (int k = 0; k < 6; ++k) vatom[i][k] = 0.0;
    }
    const double eng0 = eng_vdwl;
    double vir0[6];
    for (int k = 0; k < 6; ++k) vir0[k] = virial[k];

    double h[3];
    aligned_ = MR::common_direction(fix_magnetize_, h);
    if (halo_) {
      evaluate_halo(aligned_ ? h : 0);
    } else {
      evaluate(aligned_ ? h : 0);
      if (own_newton_) comm->reverse_comm_pair(this);
    }

    last_eval_ = update->ntimestep;
    if (set_.every > 1) {
      saved_.assign(acc_.begin(), acc_.begin() + 6 * (size_t)nadd);
      saved_eng_ = eng_vdwl - eng0;
      for (int k = 0; k < 6; ++k) saved_virial_[k] = virial[k] - vir0[k];
    }
  } else {
    // replay the forces, torques, energy and virial of the last evaluation
    if (evflag && eflag_global) eng_vdwl += saved_eng_;
    if (evflag && vflag_global)
      for (int k = 0; k < 6; ++k) virial[k] += saved_virial_[k];
  }

  const double *a = set_.every > 1 ? &saved_[0] : &acc_[0];
  double **f = atom->f;
  double **torque = atom->torque;
  for (int i = 0; i < nadd; ++i, a += 6) {
    f[i][0] += a[0], f[i][1] += a[1], f[i][2] += a[2];
    if (set_.torque) torque[i][0] += a[3], torque[i][1] += a[4], torque[i][2] += a[5];
  }

  // moments along their own fix's applied field (mode external): m x B_ext = 0
  if (set_.torque && !aligned_) add_external_torque();
  if (vflag_fdotr) virial_fdotr_compute();
  // every rank computes the last step of the run: the counts' reduction meets there
  if (halo_ && set_.halo_stats && update->ntimestep == update->laststep) print_halo_stats();
}

int PairMRDipole::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; ++i) {
    for (int k = 0; k < 6; ++k) buf[m++] = acc_[6 * i + k];
    if (comm_eatom_) buf[m++] = eatom[i];
    if (comm_vatom_)
      for (int k = 0; k < 6; ++k) buf[m++] = vatom[i][k];
  }
  return 6 + (comm_eatom_ ? 1 : 0) + (comm_vatom_ ? 6 : 0);
}

void PairMRDipole::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const int j = list[i];
    for (int k = 0; k < 6; ++k) acc_[6 * j + k] += buf[m++];
    if (comm_eatom_) eatom[j] += buf[m++];
    if (comm_vatom_)
      for (int k = 0; k < 6; ++k) vatom[j][k] += buf[m++];
  }
}

// Positions + radius and moments + nonzero flag of owned and ghost atoms, packed
// four to an atom, so the inner loops read contiguous memory; with a common
// direction h also the projections m.h (the reduced kernel's only moment input).
void PairMRDipole::pack_atoms(const double *h)
{
  double **x = atom->x;
  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  const int nall = atom->nlocal + atom->nghost;
  xs_.resize(4 * (size_t)nall);
  ms_.resize(4 * (size_t)nall);
  mh_.resize(nall);
  for (int k = 0; k < nall; ++k)
    MR::pack_atom(x[k], radius[k], mom[k], h, &xs_[4 * k], &ms_[4 * k], &mh_[k]);
}

// All pairs of the list, each once, into acc_. h: the common direction of the
// moments (the reduced kernel, torques as h x sum of A), or NULL (general kernel).
void PairMRDipole::evaluate(const double *h)
{
  pack_atoms(h);
  if (set_.near_field != MR::DipoleSettings::NEAR_NONE) prepare_near_field();
  const double *xs = &xs_[0], *ms = &ms_[0], *mh = &mh_[0], cutf = 0.5 * set_.cutoff_factor;
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const double *mi = &ms_[4 * i];
    if (mi[3] == 0.0) continue;
    const int *jl = list->firstneigh[i];
    const int jn = list->numneigh[i];
    const double *xi = &xs_[4 * i];
    const double mhi = h ? mh_[i] : 0.0;
    auto block = [&](int n) { add_batch(i, n, mi, mhi, h, 1); };  // the list: each pair once
    double *ai = &acc_[6 * i];
    near_fi_.clear();
    if (h) batch_.for_blocks<true, false>(xi, jl, jn, NEIGHMASK, xs, ms, mh, 0, cutf, ai, block);
    else batch_.for_blocks<false, false>(xi, jl, jn, NEIGHMASK, xs, ms, mh, 0, cutf, ai, block);
    for (size_t k = 0; k < near_fi_.size(); k += 3)  // the near field's, in the pairs' order
      ai[0] += near_fi_[k], ai[1] += near_fi_[k + 1], ai[2] += near_fi_[k + 2];
  }
  if (set_.near_field != MR::DipoleSettings::NEAR_NONE && !halo_) flush_near_field();
  if (h) MR::rotate_torques(h, atom->nlocal + atom->nghost, &acc_[0]);
}

// The gathered partners of i through the kernel, into the accumulators: i's row
// and the partners' rows bj (newton 1: every pair tallied whole; 0: a row
// >= nlocal takes no share, its half of energy and virial is another rank's).
void PairMRDipole::add_batch(int i, int n, const double *mi, double mhi, const double *h,
                             int newton)
{
  typedef MR::DipoleFields B;
  batch_.run(n, mi, mhi, h);
  batch_.accumulate(n, h != 0, &acc_[0]);
  if (set_.near_field != MR::DipoleSettings::NEAR_NONE && !halo_) add_near_field(i, n);
  const double *dx = batch_.col(B::DX), *dy = batch_.col(B::DY), *dz = batch_.col(B::DZ);
  const double *Fx = batch_.col(B::FX), *Fy = batch_.col(B::FY), *Fz = batch_.col(B::FZ);
  const double *U = batch_.col(B::U);
  const int *bj = batch_.rows();
  if (!evflag) return;
  const int nlocal = atom->nlocal;
  for (int k = 0; k < n; ++k)
    ev_tally_xyz(i, bj[k], nlocal, newton, U[k], 0.0, Fx[k], Fy[k], Fz[k], dx[k], dy[k], dz[k]);
  if (!vflag_global || !moment_wanted_) return;
  // the moment r_ij x F_i, weighted as ev_tally weights the virial (newton 0: half per owned atom)
  double s[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < n; ++k) {
    const double w = newton ? 1.0 : 0.5 * ((i < nlocal) + (bj[k] < nlocal));
    s[0] += w * (dy[k] * Fz[k] - dz[k] * Fy[k]);
    s[1] += w * (dz[k] * Fx[k] - dx[k] * Fz[k]);
    s[2] += w * (dx[k] * Fy[k] - dy[k] * Fx[k]);
  }
  for (int k = 0; k < 3; ++k) pvector[k] += s[k];
}

// m x mu0 H_ext of each fix's atoms; zero in mode external, where m is along H_ext.
void PairMRDipole::add_external_torque()
{
  double **torque = atom->torque;
  double **mom = fix_moment_->array_atom;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (size_t k = 0; k < fix_magnetize_.size(); ++k) {
    const double *H = fix_magnetize_[k]->state().H;
    const double B[3] = {MR::MU0 * H[0], MR::MU0 * H[1], MR::MU0 * H[2]};
    const int bit = fix_magnetize_[k]->state().groupbit;
    for (int i = 0; i < nlocal; ++i) {
      if (!(mask[i] & bit)) continue;
      double t[3];
      MR::cross3(mom[i], B, t);
      torque[i][0] += t[0], torque[i][1] += t[1], torque[i][2] += t[2];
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
  MR::allocate_pair_tables(lmp, this);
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
  set_.write(fp);
}

void PairMRDipole::read_restart_settings(FILE *fp, const int, const int)
{
  set_.read(lmp, STYLE, fp);
}
