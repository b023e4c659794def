// The case file (DESIGN.md section 4) as a plain struct tree, and its loader.
//
// Every member is SI. The initialisers are the defaults (the study's values);
// a member that is a std::optional has no default: it is set only when the
// case file gives it (and the schema says for which kinds it is required).
// The schema that maps dotted keys to these members, with types, ranges and
// requirements, lives in case_schema.cpp; `schema_reference()` prints it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bdl::orchestrator {

enum class Kind { poiseuille, sedimentation, permeability, biaxial, ucs, sand_production };
enum class DemBackend { native, liggghts };
enum class Collision { bgk, trt };
enum class Weighting { b1, b2 };
enum class SolidOperator { sc1, sc2, sc3 };
enum class LayoutArray { hex, square };
enum class Axis { x, y };
// dem.bond.model (extension): how an intact bond acts (dem_adapter/README.md).
enum class BondModel { contact, beam };
// dem.bond.shear_law (extension): constant (DESIGN.md 7) or mohr_coulomb
// (the shear strength plus friction times the compressive normal force).
enum class BondShearLaw { constant, mohr_coulomb };
// How a channel is driven: pressure lines at its ends, or the equivalent body
// force dp / L in a channel periodic along its axis.
enum class ChannelDrive { pressure, body_force };
enum class ShapeType { polygon, vertices, circle };

std::string_view to_string(Kind);
std::string_view to_string(DemBackend);
std::string_view to_string(Collision);
std::string_view to_string(ChannelDrive);
std::string_view to_string(Weighting);
std::string_view to_string(SolidOperator);
std::string_view to_string(LayoutArray);
std::string_view to_string(Axis);
std::string_view to_string(BondModel);
std::string_view to_string(BondShearLaw);
std::optional<Kind> kind_from_string(std::string_view);

using Vec2 = std::array<double, 2>;

// dem.bond; omitted = unbonded.
struct BondParams {
  double tensile_strength_n = 50.0;
  double shear_strength_n = 50.0;
  BondModel model = BondModel::contact;  // extension
  BondShearLaw shear_law = BondShearLaw::constant;  // extension
  bool operator==(const BondParams&) const = default;
};

// dem.particles.shape: exactly one of {polygon: n}, {vertices: [[x, y], ...]}, {circle: true}.
struct ParticleShape {
  ShapeType type = ShapeType::polygon;
  std::int64_t polygon_sides = 8;     // type polygon: regular n-gon
  std::vector<Vec2> vertices_m;       // type vertices: body frame, counter-clockwise, m
  bool operator==(const ParticleShape&) const = default;
};

// dem.particles.diameter: circumscribed-circle diameter, uniform by number.
struct DiameterRange {
  double min_m = 2.14e-3;
  double max_m = 3.56e-3;
  bool operator==(const DiameterRange&) const = default;
};

// dem.particles.layout: fixed grains in a periodic box (permeability).
struct LayoutParams {
  LayoutArray array = LayoutArray::hex;
  std::optional<double> porosity;     // required when the block is given
  bool operator==(const LayoutParams&) const = default;
};

struct ParticlesParams {
  ParticleShape shape;
  DiameterRange diameter;
  std::int64_t count = 2000;
  std::optional<LayoutParams> layout;
  bool operator==(const ParticlesParams&) const = default;
};

struct CompactionParams {
  double stress_pa = 12.5e3;
  double friction = 0.0;
  double target_void_ratio = 0.20;
  std::optional<double> local_damping;  // extension: while compacting; absent = dem.local_damping
  bool operator==(const CompactionParams&) const = default;
};

// dem.specimen: a ring (sand_production) or a rectangle (biaxial, ucs).
struct SpecimenParams {
  double outer_radius_m = 0.060;
  double cavity_diameter_m = 0.020;
  bool balanced_load = false;  // extension: ring loads without a resultant once compacted
  bool drill_loose = false;    // extension: drilling also takes out the loose grains at the face
  // m/s, extension (absent = none): a ring's boundary grain moving along its
  // load faster than this is not loaded until it is slower again.
  std::optional<double> boundary_speed_limit_m_s;
  std::optional<double> width_m;      // required for biaxial, ucs
  std::optional<double> height_m;     // required for biaxial, ucs
  CompactionParams compaction;
  bool operator==(const SpecimenParams&) const = default;
};

struct LiggghtsParams {
  std::string script;                 // LIGGGHTS input script, relative to the working directory
  bool operator==(const LiggghtsParams&) const = default;
};

struct DemParams {
  DemBackend backend = DemBackend::native;
  double depth_m = 1.0;
  double density_kg_m3 = 3000.0;
  double friction = 0.6;
  double normal_stiffness_n_m = 2.0e8;
  double shear_stiffness_n_m = 2.0e8;
  double local_damping = 0.1;
  double time_step_safety = 0.2;
  std::int64_t threads = 1;           // extension: contact and integration threads in dem_adapter
  std::optional<BondParams> bond;
  ParticlesParams particles;
  SpecimenParams specimen;
  std::optional<LiggghtsParams> liggghts;  // required for backend liggghts
  bool operator==(const DemParams&) const = default;
};

struct LbmParams {
  double spacing_m = 2.0e-4;          // required for kind poiseuille (the study varies it)
  double tau = 0.521;
  double density_kg_m3 = 803.0;
  double viscosity_m2_s = 3.0e-5;
  Collision collision = Collision::bgk;
  double hydraulic_radius_multiplier = 0.8;
  Weighting weighting = Weighting::b1;
  SolidOperator solid_operator = SolidOperator::sc1;
  std::int64_t threads = 1;           // extension: solver threads in lbm_server
  bool operator==(const LbmParams&) const = default;
};

struct ScheduleParams {
  std::vector<double> confining_stress_pa{50e3, 100e3, 200e3, 300e3, 400e3,
                                          500e3, 600e3, 700e3, 800e3};
  std::int64_t cycles_per_stage = 2000000;
  std::vector<double> pressure_ramp_pa{0.0, 1.5e3, 3.0e3, 4.5e3, 6.0e3};
  bool stop_at_catastrophic = true;
  // Extension: DEM cycles over which each new stress and each new pressure
  // difference is reached (about ten increments; 0 = a step); omitted = one
  // output.every, as before the key. At most the stage (stress) and half
  // the segment (pressure).
  std::optional<std::int64_t> ramp_cycles;
  bool operator==(const ScheduleParams&) const = default;
};

struct CatastrophicCriteria {
  double produced_fraction = 0.10;
  double stress_relaxation = 0.5;
  bool operator==(const CatastrophicCriteria&) const = default;
};

struct CriteriaParams {
  CatastrophicCriteria catastrophic;
  bool operator==(const CriteriaParams&) const = default;
};

struct OutputParams {
  std::string dir;                    // default results/<name>; --out overrides
  std::int64_t every = 10000;         // cycles between time-series rows
  std::int64_t snapshot_every = 200000;  // cycles between VTK snapshots, 0 = none
  bool operator==(const OutputParams&) const = default;
};

// poiseuille: the study's Table 1; tolerance, max_steps are extensions.
struct PoiseuilleParams {
  double width_m = 0.1;               // a, plates at y = 0 and y = a
  double length_m = 0.1;              // L, between the pressure lines
  double pressure_difference_pa = 5.78e-3;
  ChannelDrive drive = ChannelDrive::pressure;
  double tolerance = 1e-9;            // steady state: relative change per step below this
  std::int64_t max_steps = 3000000;
  bool operator==(const PoiseuilleParams&) const = default;
};

// sedimentation: defaults after the single-disc benchmark (Wu & Shu 2010 setup).
struct SedimentationParams {
  Vec2 container_m{0.02, 0.06};
  Vec2 start_m{0.01, 0.04};
  Vec2 gravity_m_s2{0.0, -9.81};
  std::optional<double> duration_s;   // required
  bool operator==(const SedimentationParams&) const = default;
};

struct BiaxialParams {
  double confining_stress_pa = 50e3;
  std::optional<double> strain_rate_1_s;   // required
  std::optional<double> max_axial_strain;  // required
  bool operator==(const BiaxialParams&) const = default;
};

struct UcsParams {
  std::optional<double> strain_rate_1_s;   // required
  std::optional<double> max_axial_strain;  // required
  bool operator==(const UcsParams&) const = default;
};

struct PermeabilityParams {
  std::optional<double> pressure_gradient_pa_m;  // required
  Axis axis = Axis::x;
  double tolerance = 1e-5;            // extension: relative change of q per check that counts as steady
  std::int64_t check_every = 500;     // extension: LBM steps between checks
  std::int64_t max_steps = 200000;    // extension
  bool operator==(const PermeabilityParams&) const = default;
};

struct Case {
  std::string name;                   // required
  Kind kind = Kind::poiseuille;       // required
  std::uint64_t seed = 42;
  DemParams dem;
  LbmParams lbm;
  ScheduleParams schedule;
  CriteriaParams criteria;
  OutputParams output;
  // The block of the case's kind is always set; the others only when given.
  std::optional<PoiseuilleParams> poiseuille;
  std::optional<SedimentationParams> sedimentation;
  std::optional<BiaxialParams> biaxial;
  std::optional<UcsParams> ucs;
  std::optional<PermeabilityParams> permeability;
  bool operator==(const Case&) const = default;
};

// One problem found in a case: `origin` is "FILE:LINE" or "--set KEY=VALUE".
struct Diagnostic {
  std::string origin;
  std::string key;      // dotted path; empty for file-level problems
  std::string message;
  // "CASE.yaml:12: key 'lbm.tau': must be > 0.5 (got 0.4)"
  std::string to_string() const;
};

// Thrown by load_case / parse_case: every problem found, in file order.
class CaseError : public std::runtime_error {
 public:
  explicit CaseError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

struct LoadResult {
  std::optional<Case> value;          // set when diagnostics is empty
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return value.has_value(); }
};

// `overrides` are "KEY=VALUE" strings (as given to --set): dotted key, YAML value.
// They are applied to the document before validation. A value of null (~)
// removes the key, so its default applies again.
// `source_name` names the text in messages (normally the file path).
LoadResult try_parse_case(const std::string& yaml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides = {});
LoadResult try_load_case(const std::string& path, const std::vector<std::string>& overrides = {});
Case parse_case(const std::string& yaml_text, const std::string& source_name,
                const std::vector<std::string>& overrides = {});
Case load_case(const std::string& path, const std::vector<std::string>& overrides = {});

// The filled-in case as YAML (every key with its value, defaults included;
// blocks of other kinds only when they were given). Loading it again gives an
// equal Case. `header_comment` lines are written first, each prefixed "# ".
std::string emit_case_yaml(const Case& c, const std::vector<std::string>& header_comment = {});

// The schema as a Markdown table: key, type, default, allowed values, required for.
std::string schema_reference();

// The output folder of a case: output.dir, or results/<name> when empty.
std::string output_dir_of(const Case& c);

}  // namespace bdl::orchestrator
