// The case schema: one table row per key (dotted path, type, range, which kinds
// require it, and the struct member it fills). Validation, defaults, --set
// overrides, emission of case.yaml and the Markdown reference all read this
// one table; the defaults themselves are the initialisers in case.hpp.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "bdl/orchestrator/case.hpp"

namespace bdl::orchestrator {

// ------------------------------------------------------------------ enum names

namespace {

template <class E>
struct EnumNames;
template <>
struct EnumNames<Kind> {
  static constexpr std::array<std::string_view, 6> names{
      "poiseuille", "sedimentation", "permeability", "biaxial", "ucs", "sand_production"};
};
template <>
struct EnumNames<DemBackend> {
  static constexpr std::array<std::string_view, 2> names{"native", "liggghts"};
};
template <>
struct EnumNames<Collision> {
  static constexpr std::array<std::string_view, 2> names{"bgk", "trt"};
};
template <>
struct EnumNames<ChannelDrive> {
  static constexpr std::array<std::string_view, 2> names{"pressure", "body_force"};
};
template <>
struct EnumNames<Weighting> {
  static constexpr std::array<std::string_view, 2> names{"b1", "b2"};
};
template <>
struct EnumNames<SolidOperator> {
  static constexpr std::array<std::string_view, 3> names{"sc1", "sc2", "sc3"};
};
template <>
struct EnumNames<LayoutArray> {
  static constexpr std::array<std::string_view, 2> names{"hex", "square"};
};
template <>
struct EnumNames<Axis> {
  static constexpr std::array<std::string_view, 2> names{"x", "y"};
};
template <>
struct EnumNames<BondModel> {
  static constexpr std::array<std::string_view, 2> names{"contact", "beam"};
};
template <>
struct EnumNames<BondShearLaw> {
  static constexpr std::array<std::string_view, 2> names{"constant", "mohr_coulomb"};
};

template <class E>
std::string_view enum_name(E e) {
  const auto i = static_cast<std::size_t>(e);
  return i < EnumNames<E>::names.size() ? EnumNames<E>::names[i] : std::string_view("?");
}

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

template <class T, class = void>
struct is_enum_with_names : std::false_type {};
template <class T>
struct is_enum_with_names<T, std::void_t<decltype(EnumNames<T>::names)>> : std::true_type {};

}  // namespace

std::string_view to_string(Kind v) { return enum_name(v); }
std::string_view to_string(DemBackend v) { return enum_name(v); }
std::string_view to_string(Collision v) { return enum_name(v); }
std::string_view to_string(ChannelDrive v) { return enum_name(v); }
std::string_view to_string(Weighting v) { return enum_name(v); }
std::string_view to_string(SolidOperator v) { return enum_name(v); }
std::string_view to_string(LayoutArray v) { return enum_name(v); }
std::string_view to_string(Axis v) { return enum_name(v); }
std::string_view to_string(BondModel v) { return enum_name(v); }
std::string_view to_string(BondShearLaw v) { return enum_name(v); }

std::optional<Kind> kind_from_string(std::string_view s) {
  const auto& n = EnumNames<Kind>::names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (n[i] == s) return static_cast<Kind>(i);
  }
  return std::nullopt;
}

// ------------------------------------------------------------------ diagnostics

std::string Diagnostic::to_string() const {
  std::string s = origin;
  if (!key.empty()) s += ": key '" + key + "'";
  s += ": " + message;
  return s;
}

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& d) {
  std::string s;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (i) s += '\n';
    s += d[i].to_string();
  }
  return s;
}
}  // namespace

CaseError::CaseError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

// ------------------------------------------------------------------ helpers

namespace {

// Shortest text that reads back as the same double; always recognisably a
// float (has a '.', exponent with sign) so that YAML 1.1 readers agree.
std::string format_double(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  const auto e = s.find_first_of("eE");
  if (s.find('.') == std::string::npos && s.find("inf") == std::string::npos &&
      s.find("nan") == std::string::npos) {
    if (e == std::string::npos) {
      s += ".0";
    } else {
      s.insert(e, ".0");
    }
  }
  return s;
}

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return n.Scalar();
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

bool is_quoted(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "!"; }

std::optional<double> parse_number(const YAML::Node& n) {
  if (!n.IsScalar() || is_quoted(n)) return std::nullopt;
  const std::string& s = n.Scalar();
  if (s.empty()) return std::nullopt;
  std::string t = s;
  if (t[0] == '+') t.erase(0, 1);
  double v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_integer(const YAML::Node& n) {
  if (!n.IsScalar() || is_quoted(n)) return std::nullopt;
  std::string t = n.Scalar();
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  std::int64_t v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec == std::errc() && r.ptr == t.data() + t.size()) return v;
  // 3e6 and 2.0e6 are integers too when they are whole numbers.
  auto d = parse_number(n);
  if (d && std::isfinite(*d) && std::floor(*d) == *d && std::fabs(*d) <= 9.007199254740992e15) {
    return static_cast<std::int64_t>(*d);
  }
  return std::nullopt;
}

std::optional<bool> parse_bool(const YAML::Node& n) {
  if (!n.IsScalar() || is_quoted(n)) return std::nullopt;
  std::string s = n.Scalar();
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  return std::nullopt;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string parent_of(const std::string& path) {
  const auto p = path.rfind('.');
  return p == std::string::npos ? std::string() : path.substr(0, p);
}

std::string last_of(const std::string& path) {
  const auto p = path.rfind('.');
  return p == std::string::npos ? path : path.substr(p + 1);
}

// ------------------------------------------------------------------ the table

enum class VType { group, number, integer, boolean, string, choice, number_list, pair, vertex_list };

constexpr unsigned bit(Kind k) { return 1u << static_cast<unsigned>(k); }
constexpr unsigned kAllKinds = (1u << 6) - 1;

struct Field {
  std::string path;
  VType type = VType::group;
  std::string unit;
  std::string doc;
  // Numeric range of the value (number, integer) or of each item (lists).
  std::optional<double> lo, hi;
  bool lo_open = false, hi_open = false;
  std::vector<std::string> choices;
  std::size_t min_items = 0;
  unsigned required_kinds = 0;  // leaf: required when its block is in use and the kind is one of these
  // Groups.
  bool optional_block = false;      // struct member is std::optional, set when the block is given
  std::optional<Kind> kind_block;   // ... or when the case is of this kind
  bool exactly_one = false;         // exactly one child key (dem.particles.shape)
  std::function<void(Case&)> engage;
  std::function<bool(const Case&)> engaged;
  // Leaves.
  std::function<void(Case&, const YAML::Node&)> set;  // the node has been checked
  std::function<YAML::Node(const Case&)> get;         // null Node: nothing to write
  std::function<std::optional<std::string>(const YAML::Node&)> extra_check;

  Field& gt(double v) { lo = v; lo_open = true; return *this; }
  Field& ge(double v) { lo = v; lo_open = false; return *this; }
  Field& lt(double v) { hi = v; hi_open = true; return *this; }
  Field& le(double v) { hi = v; hi_open = false; return *this; }
  Field& required(unsigned kinds = kAllKinds) { required_kinds = kinds; return *this; }
  Field& items(std::size_t n) { min_items = n; return *this; }
  Field& check(std::function<std::optional<std::string>(const YAML::Node&)> f) {
    extra_check = std::move(f);
    return *this;
  }
};

// Value <-> YAML node for the member types the case uses.
template <class T>
YAML::Node to_node(const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    return YAML::Node(format_double(v));
  } else if constexpr (std::is_same_v<T, bool>) {
    return YAML::Node(std::string(v ? "true" : "false"));
  } else if constexpr (std::is_integral_v<T>) {
    return YAML::Node(std::to_string(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return YAML::Node(v);
  } else if constexpr (is_enum_with_names<T>::value) {
    return YAML::Node(std::string(enum_name(v)));
  } else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, Vec2>) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (double x : v) n.push_back(YAML::Node(format_double(x)));
    n.SetStyle(YAML::EmitterStyle::Flow);
    return n;
  } else if constexpr (std::is_same_v<T, std::vector<Vec2>>) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const auto& p : v) n.push_back(to_node(p));
    n.SetStyle(YAML::EmitterStyle::Flow);
    return n;
  } else {
    static_assert(sizeof(T) == 0, "no YAML mapping for this member type");
  }
}

template <class T>
T from_node(const YAML::Node& n) {
  if constexpr (std::is_same_v<T, double>) {
    return *parse_number(n);
  } else if constexpr (std::is_same_v<T, bool>) {
    return *parse_bool(n);
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(*parse_integer(n));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return n.Scalar();
  } else if constexpr (is_enum_with_names<T>::value) {
    const auto& names = EnumNames<T>::names;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == n.Scalar()) return static_cast<T>(i);
    }
    return static_cast<T>(0);
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    std::vector<double> v;
    for (const auto& x : n) v.push_back(*parse_number(x));
    return v;
  } else if constexpr (std::is_same_v<T, Vec2>) {
    return Vec2{*parse_number(n[0]), *parse_number(n[1])};
  } else if constexpr (std::is_same_v<T, std::vector<Vec2>>) {
    std::vector<Vec2> v;
    for (const auto& p : n) v.push_back(from_node<Vec2>(p));
    return v;
  } else {
    static_assert(sizeof(T) == 0, "no YAML mapping for this member type");
  }
}

template <class T>
constexpr VType vtype_of() {
  if constexpr (std::is_same_v<T, double>) return VType::number;
  else if constexpr (std::is_same_v<T, bool>) return VType::boolean;
  else if constexpr (std::is_integral_v<T>) return VType::integer;
  else if constexpr (std::is_same_v<T, std::string>) return VType::string;
  else if constexpr (is_enum_with_names<T>::value) return VType::choice;
  else if constexpr (std::is_same_v<T, std::vector<double>>) return VType::number_list;
  else if constexpr (std::is_same_v<T, Vec2>) return VType::pair;
  else if constexpr (std::is_same_v<T, std::vector<Vec2>>) return VType::vertex_list;
  else static_assert(sizeof(T) == 0, "no schema type for this member type");
}

#define BDL_ACC(expr) [](Case & c) -> decltype(auto) { return (c.expr); }

class Schema {
 public:
  std::vector<Field> fields;
  std::map<std::string, std::size_t> index;

  const Field* find(const std::string& path) const {
    auto it = index.find(path);
    return it == index.end() ? nullptr : &fields[it->second];
  }

  Field& add(Field f) {
    index[f.path] = fields.size();
    fields.push_back(std::move(f));
    return fields.back();
  }

  Field& group(std::string path, std::string doc = {}) {
    Field f;
    f.path = std::move(path);
    f.type = VType::group;
    f.doc = std::move(doc);
    f.engaged = [](const Case&) { return true; };
    f.engage = [](Case&) {};
    return add(std::move(f));
  }

  template <class Acc>
  Field& optional_group(std::string path, Acc acc, std::string doc = {}) {
    Field& f = group(std::move(path), std::move(doc));
    f.optional_block = true;
    f.engaged = [acc](const Case& c) { return acc(const_cast<Case&>(c)).has_value(); };
    f.engage = [acc](Case& c) {
      auto& o = acc(c);
      if (!o) o.emplace();
    };
    return f;
  }

  template <class Acc>
  Field& kind_group(std::string path, Kind k, Acc acc, std::string doc = {}) {
    Field& f = optional_group(std::move(path), acc, std::move(doc));
    f.kind_block = k;
    return f;
  }

  template <class Acc>
  Field& leaf(std::string path, Acc acc, std::string unit, std::string doc) {
    using T = std::remove_cvref_t<decltype(acc(std::declval<Case&>()))>;
    Field f;
    f.path = std::move(path);
    f.unit = std::move(unit);
    f.doc = std::move(doc);
    if constexpr (is_optional<T>::value) {
      using V = typename T::value_type;
      f.type = vtype_of<V>();
      if constexpr (is_enum_with_names<V>::value) {
        for (auto n : EnumNames<V>::names) f.choices.emplace_back(n);
      }
      f.set = [acc](Case& c, const YAML::Node& n) { acc(c) = from_node<V>(n); };
      f.get = [acc](const Case& c) {
        const auto& o = acc(const_cast<Case&>(c));
        return o ? to_node(*o) : YAML::Node();
      };
    } else {
      f.type = vtype_of<T>();
      if constexpr (is_enum_with_names<T>::value) {
        for (auto n : EnumNames<T>::names) f.choices.emplace_back(n);
      }
      if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
        f.lo = 0;
      }
      f.set = [acc](Case& c, const YAML::Node& n) { acc(c) = from_node<T>(n); };
      f.get = [acc](const Case& c) { return to_node(acc(const_cast<Case&>(c))); };
    }
    return add(std::move(f));
  }
};

std::optional<std::string> check_name(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  const bool ok = !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char ch) {
    return std::isalnum(ch) || ch == '_' || ch == '-' || ch == '.';
  }) && s[0] != '.';
  if (!ok) return "must be letters, digits, '_', '-' or '.', not starting with '.' (got '" + s + "')";
  return std::nullopt;
}

const Schema& schema() {
  static const Schema s = [] {
    Schema t;
    t.leaf("name", BDL_ACC(name), "", "run name; the default output folder is results/<name>")
        .required()
        .check(check_name);
    t.leaf("kind", BDL_ACC(kind), "", "what the run does").required();
    t.leaf("seed", BDL_ACC(seed), "", "every random choice derives from it");

    t.group("dem", "solids: the DEM side");
    t.leaf("dem.backend", BDL_ACC(dem.backend), "", "native polygon DEM or LIGGGHTS");
    t.leaf("dem.depth", BDL_ACC(dem.depth_m), "m", "out-of-plane thickness of the 2D model").gt(0);
    t.leaf("dem.density", BDL_ACC(dem.density_kg_m3), "kg/m3", "grain density").gt(0);
    t.leaf("dem.friction", BDL_ACC(dem.friction), "", "Coulomb friction coefficient").ge(0);
    t.leaf("dem.normal_stiffness", BDL_ACC(dem.normal_stiffness_n_m), "N/m", "k_n").gt(0);
    t.leaf("dem.shear_stiffness", BDL_ACC(dem.shear_stiffness_n_m), "N/m", "k_s").ge(0);
    t.leaf("dem.local_damping", BDL_ACC(dem.local_damping), "", "non-viscous (Cundall) damping")
        .ge(0).le(1);
    t.leaf("dem.time_step_safety", BDL_ACC(dem.time_step_safety), "",
           "dt_dem0 = safety * sqrt(m_min / k_n)").gt(0).le(1);
    t.leaf("dem.threads", BDL_ACC(dem.threads), "", "contact and integration threads in dem_adapter (native)")
        .ge(1).le(1024);
    t.optional_group("dem.bond", BDL_ACC(dem.bond), "cement bonds; omitted = unbonded");
    t.leaf("dem.bond.tensile_strength", BDL_ACC(dem.bond->tensile_strength_n), "N",
           "tensile strength of a bond").ge(0);
    t.leaf("dem.bond.shear_strength", BDL_ACC(dem.bond->shear_strength_n), "N",
           "shear strength of a bond").ge(0);
    t.leaf("dem.bond.model", BDL_ACC(dem.bond->model), "",
           "extension: contact (DESIGN.md 7) or beam (springs and bending between the anchors)");
    t.leaf("dem.bond.shear_law", BDL_ACC(dem.bond->shear_law), "",
           "extension: constant (DESIGN.md 7: breaks at shear_strength) or mohr_coulomb (at shear_strength + "
           "friction * compressive normal force, then drops to friction)");
    t.group("dem.particles");
    {
      Field& g = t.group("dem.particles.shape", "exactly one of polygon, vertices, circle");
      g.exactly_one = true;
      Field f;
      f.path = "dem.particles.shape.polygon";
      f.type = VType::integer;
      f.doc = "regular n-gon";
      f.ge(3);
      f.set = [](Case& c, const YAML::Node& n) {
        c.dem.particles.shape = ParticleShape{ShapeType::polygon, *parse_integer(n), {}};
      };
      f.get = [](const Case& c) {
        return c.dem.particles.shape.type == ShapeType::polygon
                   ? to_node(c.dem.particles.shape.polygon_sides)
                   : YAML::Node();
      };
      t.add(f);
      Field v;
      v.path = "dem.particles.shape.vertices";
      v.type = VType::vertex_list;
      v.unit = "m";
      v.doc = "convex polygon, body frame, counter-clockwise [[x, y], ...]";
      v.min_items = 3;
      v.set = [](Case& c, const YAML::Node& n) {
        c.dem.particles.shape = ParticleShape{ShapeType::vertices, 0, from_node<std::vector<Vec2>>(n)};
      };
      v.get = [](const Case& c) {
        return c.dem.particles.shape.type == ShapeType::vertices ? to_node(c.dem.particles.shape.vertices_m)
                                                                 : YAML::Node();
      };
      v.extra_check = [](const YAML::Node& n) -> std::optional<std::string> {
        const auto p = from_node<std::vector<Vec2>>(n);
        const std::size_t m = p.size();
        double area2 = 0;
        for (std::size_t i = 0; i < m; ++i) {
          const auto& a = p[i];
          const auto& b = p[(i + 1) % m];
          const auto& c = p[(i + 2) % m];
          area2 += a[0] * b[1] - b[0] * a[1];
          const double cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
          if (cross <= 0) return std::string("must be a convex polygon listed counter-clockwise");
        }
        if (area2 <= 0) return std::string("must be a convex polygon listed counter-clockwise");
        return std::nullopt;
      };
      t.add(v);
      Field ci;
      ci.path = "dem.particles.shape.circle";
      ci.type = VType::boolean;
      ci.doc = "disc (circle: true)";
      ci.set = [](Case& c, const YAML::Node&) {
        c.dem.particles.shape = ParticleShape{ShapeType::circle, 0, {}};
      };
      ci.get = [](const Case& c) {
        return c.dem.particles.shape.type == ShapeType::circle ? to_node(true) : YAML::Node();
      };
      ci.extra_check = [](const YAML::Node& n) -> std::optional<std::string> {
        if (!*parse_bool(n)) return std::string("must be true (choose polygon or vertices instead)");
        return std::nullopt;
      };
      t.add(ci);
    }
    t.group("dem.particles.diameter", "circumscribed-circle diameter, uniform by number");
    t.leaf("dem.particles.diameter.min", BDL_ACC(dem.particles.diameter.min_m), "m", "").gt(0);
    t.leaf("dem.particles.diameter.max", BDL_ACC(dem.particles.diameter.max_m), "m", "").gt(0);
    t.leaf("dem.particles.count", BDL_ACC(dem.particles.count), "", "number of grains").ge(1);
    t.optional_group("dem.particles.layout", BDL_ACC(dem.particles.layout),
                     "fixed grains on a periodic array (permeability)");
    t.leaf("dem.particles.layout.array", BDL_ACC(dem.particles.layout->array), "", "");
    t.leaf("dem.particles.layout.porosity", BDL_ACC(dem.particles.layout->porosity), "", "")
        .gt(0).lt(1).required();
    t.group("dem.specimen", "a ring (sand_production) or a rectangle (biaxial, ucs)");
    t.leaf("dem.specimen.outer_radius", BDL_ACC(dem.specimen.outer_radius_m), "m", "ring").gt(0);
    t.leaf("dem.specimen.cavity_diameter", BDL_ACC(dem.specimen.cavity_diameter_m), "m", "ring")
        .gt(0);
    t.leaf("dem.specimen.balanced_load", BDL_ACC(dem.specimen.balanced_load), "",
           "extension, ring: once compacted, boundary loads without a resultant");
    t.leaf("dem.specimen.drill_loose", BDL_ACC(dem.specimen.drill_loose), "",
           "extension, ring: drilling also takes out the grains without a bond at the face");
    t.leaf("dem.specimen.boundary_speed_limit", BDL_ACC(dem.specimen.boundary_speed_limit_m_s), "m/s",
           "extension, ring (native): a boundary grain that its load drives (v.f > 0) and whose surface moves "
           "faster than this (|v| + |omega| r) is not loaded; "
           "omitted = no limit")
        .gt(0);
    t.leaf("dem.specimen.width", BDL_ACC(dem.specimen.width_m), "m", "rectangle")
        .gt(0).required(bit(Kind::biaxial) | bit(Kind::ucs));
    t.leaf("dem.specimen.height", BDL_ACC(dem.specimen.height_m), "m", "rectangle")
        .gt(0).required(bit(Kind::biaxial) | bit(Kind::ucs));
    t.group("dem.specimen.compaction");
    t.leaf("dem.specimen.compaction.stress", BDL_ACC(dem.specimen.compaction.stress_pa), "Pa", "")
        .gt(0);
    t.leaf("dem.specimen.compaction.friction", BDL_ACC(dem.specimen.compaction.friction), "",
           "grain friction during compaction").ge(0);
    t.leaf("dem.specimen.compaction.target_void_ratio",
           BDL_ACC(dem.specimen.compaction.target_void_ratio), "", "planar void ratio").gt(0);
    t.leaf("dem.specimen.compaction.local_damping", BDL_ACC(dem.specimen.compaction.local_damping), "",
           "local damping while compacting (native); omitted = dem.local_damping").ge(0).le(1);
    t.optional_group("dem.liggghts", BDL_ACC(dem.liggghts), "only for backend liggghts");
    t.leaf("dem.liggghts.script", BDL_ACC(dem.liggghts->script), "", "LIGGGHTS input script")
        .required();

    t.group("lbm", "fluid: the lattice-Boltzmann side");
    t.leaf("lbm.spacing", BDL_ACC(lbm.spacing_m), "m", "lattice spacing h")
        .gt(0).required(bit(Kind::poiseuille));
    t.leaf("lbm.tau", BDL_ACC(lbm.tau), "", "relaxation time").gt(0.5);
    t.leaf("lbm.density", BDL_ACC(lbm.density_kg_m3), "kg/m3", "fluid density").gt(0);
    t.leaf("lbm.viscosity", BDL_ACC(lbm.viscosity_m2_s), "m2/s", "kinematic viscosity").gt(0);
    t.leaf("lbm.collision", BDL_ACC(lbm.collision), "", "");
    t.leaf("lbm.hydraulic_radius_multiplier", BDL_ACC(lbm.hydraulic_radius_multiplier), "", "")
        .gt(0).le(1);
    t.leaf("lbm.weighting", BDL_ACC(lbm.weighting), "", "b1: eq. 12 | b2: B = solid fraction");
    t.leaf("lbm.solid_operator", BDL_ACC(lbm.solid_operator), "", "");
    t.leaf("lbm.threads", BDL_ACC(lbm.threads), "", "solver threads in lbm_server").ge(1).le(1024);

    t.group("schedule", "sand_production stages");
    t.leaf("schedule.confining_stress", BDL_ACC(schedule.confining_stress_pa), "Pa",
           "stress levels, increasing")
        .gt(0).items(1);
    t.leaf("schedule.cycles_per_stage", BDL_ACC(schedule.cycles_per_stage), "",
           "DEM cycles per stress level").ge(1);
    t.leaf("schedule.pressure_ramp", BDL_ACC(schedule.pressure_ramp_pa), "Pa",
           "outer minus inner, equal shares of a stage")
        .ge(0).items(1);
    t.leaf("schedule.stop_at_catastrophic", BDL_ACC(schedule.stop_at_catastrophic), "", "");
    t.leaf("schedule.ramp_cycles", BDL_ACC(schedule.ramp_cycles), "",
           "extension: cycles of each stress and pressure ramp (0 = a step; at most the stage, half the "
           "segment); omitted = output.every")
        .ge(0);

    t.group("criteria");
    t.group("criteria.catastrophic");
    t.leaf("criteria.catastrophic.produced_fraction",
           BDL_ACC(criteria.catastrophic.produced_fraction), "", "")
        .gt(0).le(1);
    t.leaf("criteria.catastrophic.stress_relaxation",
           BDL_ACC(criteria.catastrophic.stress_relaxation), "", "")
        .gt(0).le(1);

    t.group("output");
    t.leaf("output.dir", BDL_ACC(output.dir), "", "relative to the working directory; --out overrides");
    t.leaf("output.every", BDL_ACC(output.every), "", "cycles between time-series rows").ge(1);
    t.leaf("output.snapshot_every", BDL_ACC(output.snapshot_every), "",
           "cycles between VTK snapshots (0 = none)").ge(0);

    t.kind_group("poiseuille", Kind::poiseuille, BDL_ACC(poiseuille), "the study's Table 1");
    t.leaf("poiseuille.width", BDL_ACC(poiseuille->width_m), "m", "channel width a").gt(0);
    t.leaf("poiseuille.length", BDL_ACC(poiseuille->length_m), "m", "channel length L").gt(0);
    t.leaf("poiseuille.pressure_difference", BDL_ACC(poiseuille->pressure_difference_pa), "Pa",
           "inlet minus outlet").gt(0);
    t.leaf("poiseuille.drive", BDL_ACC(poiseuille->drive), "",
           "pressure: pressure lines L apart; body_force: dp / L in an x-periodic channel");
    t.leaf("poiseuille.tolerance", BDL_ACC(poiseuille->tolerance), "",
           "steady state: relative velocity change per step below this").gt(0).lt(1);
    t.leaf("poiseuille.max_steps", BDL_ACC(poiseuille->max_steps), "",
           "give up after this many LBM steps").ge(1);

    t.kind_group("sedimentation", Kind::sedimentation, BDL_ACC(sedimentation),
                 "single grain settling in a closed container");
    t.leaf("sedimentation.container", BDL_ACC(sedimentation->container_m), "m", "[width, height]")
        .gt(0);
    t.leaf("sedimentation.start", BDL_ACC(sedimentation->start_m), "m", "[x, y] of the grain");
    t.leaf("sedimentation.gravity", BDL_ACC(sedimentation->gravity_m_s2), "m/s2", "[gx, gy]");
    t.leaf("sedimentation.duration", BDL_ACC(sedimentation->duration_s), "s", "simulated time")
        .gt(0).required(bit(Kind::sedimentation));

    t.kind_group("biaxial", Kind::biaxial, BDL_ACC(biaxial));
    t.leaf("biaxial.confining_stress", BDL_ACC(biaxial->confining_stress_pa), "Pa", "").gt(0);
    t.leaf("biaxial.strain_rate", BDL_ACC(biaxial->strain_rate_1_s), "1/s", "axial strain rate")
        .gt(0).required(bit(Kind::biaxial));
    t.leaf("biaxial.max_axial_strain", BDL_ACC(biaxial->max_axial_strain), "", "")
        .gt(0).lt(1).required(bit(Kind::biaxial));

    t.kind_group("ucs", Kind::ucs, BDL_ACC(ucs));
    t.leaf("ucs.strain_rate", BDL_ACC(ucs->strain_rate_1_s), "1/s", "axial strain rate")
        .gt(0).required(bit(Kind::ucs));
    t.leaf("ucs.max_axial_strain", BDL_ACC(ucs->max_axial_strain), "", "")
        .gt(0).lt(1).required(bit(Kind::ucs));

    t.kind_group("permeability", Kind::permeability, BDL_ACC(permeability));
    t.leaf("permeability.pressure_gradient", BDL_ACC(permeability->pressure_gradient_pa_m), "Pa/m",
           "driving pressure gradient")
        .gt(0).required(bit(Kind::permeability));
    t.leaf("permeability.axis", BDL_ACC(permeability->axis), "", "flow direction");
    t.leaf("permeability.tolerance", BDL_ACC(permeability->tolerance), "",
           "steady state: relative change of the mean velocity per check below this").gt(0).lt(1);
    t.leaf("permeability.check_every", BDL_ACC(permeability->check_every), "", "LBM steps between checks").ge(1);
    t.leaf("permeability.max_steps", BDL_ACC(permeability->max_steps), "", "give up after this many LBM steps")
        .ge(1);
    return t;
  }();
  return s;
}

#undef BDL_ACC

// ------------------------------------------------------------------ checking one value

// Numbers in messages: shortest round-trip text, as a reader would write it.
std::string plain_number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string range_text(const Field& f) {
  if (f.lo && f.hi) {
    return "in " + std::string(f.lo_open ? "(" : "[") + plain_number(*f.lo) + ", " +
           plain_number(*f.hi) + (f.hi_open ? ")" : "]");
  }
  if (f.lo) return std::string(f.lo_open ? "> " : ">= ") + plain_number(*f.lo);
  if (f.hi) return std::string(f.hi_open ? "< " : "<= ") + plain_number(*f.hi);
  return {};
}

bool in_range(const Field& f, double v) {
  if (f.lo && (f.lo_open ? !(v > *f.lo) : !(v >= *f.lo))) return false;
  if (f.hi && (f.hi_open ? !(v < *f.hi) : !(v <= *f.hi))) return false;
  return true;
}

// A number with the field's range; `what` prefixes messages for list items.
std::optional<std::string> check_number(const Field& f, const YAML::Node& n, const std::string& what) {
  const auto v = parse_number(n);
  if (!v) return what + "must be a number (got " + (is_quoted(n) ? "'" + n.Scalar() + "'" : describe(n)) + ")";
  if (!std::isfinite(*v)) return what + "must be a finite number (got " + n.Scalar() + ")";
  if (!in_range(f, *v)) return what + "must be " + range_text(f) + " (got " + n.Scalar() + ")";
  return std::nullopt;
}

std::optional<std::string> check_pair(const Field& f, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence() || n.size() != 2) {
    return what + "must be a list of two numbers [a, b] (got " + describe(n) + ")";
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (auto e = check_number(f, n[i], what + (i == 0 ? "first" : "second") + " item ")) return e;
  }
  return std::nullopt;
}

std::vector<std::string> check_leaf(const Field& f, const YAML::Node& n) {
  std::vector<std::string> out;
  if (n.IsNull()) {
    out.push_back("has no value");
    return out;
  }
  switch (f.type) {
    case VType::number:
      if (auto e = check_number(f, n, "")) out.push_back(*e);
      break;
    case VType::integer: {
      const auto v = parse_integer(n);
      if (!v) {
        out.push_back("must be an integer (got " + (is_quoted(n) ? "'" + n.Scalar() + "'" : describe(n)) + ")");
      } else if (!in_range(f, static_cast<double>(*v))) {
        out.push_back("must be " + range_text(f) + " (got " + n.Scalar() + ")");
      }
      break;
    }
    case VType::boolean:
      if (!parse_bool(n)) out.push_back("must be true or false (got " + describe(n) + ")");
      break;
    case VType::string:
      if (!n.IsScalar()) {
        out.push_back("must be a string (got " + describe(n) + ")");
      } else if (n.Scalar().empty()) {
        out.push_back("must not be empty");
      }
      break;
    case VType::choice: {
      std::string list;
      for (std::size_t i = 0; i < f.choices.size(); ++i) list += (i ? ", " : "") + f.choices[i];
      if (!n.IsScalar() || std::find(f.choices.begin(), f.choices.end(), n.Scalar()) == f.choices.end()) {
        out.push_back("must be one of " + list + " (got " + describe(n) + ")");
      }
      break;
    }
    case VType::number_list:
      if (!n.IsSequence()) {
        out.push_back("must be a list of numbers (got " + describe(n) + ")");
        break;
      }
      if (n.size() < f.min_items) {
        out.push_back("must have at least " + std::to_string(f.min_items) + " item(s) (got " +
                      std::to_string(n.size()) + ")");
      }
      for (std::size_t i = 0; i < n.size(); ++i) {
        if (auto e = check_number(f, n[i], "item " + std::to_string(i + 1) + ": ")) out.push_back(*e);
      }
      break;
    case VType::pair:
      if (auto e = check_pair(f, n, "")) out.push_back(*e);
      break;
    case VType::vertex_list:
      if (!n.IsSequence()) {
        out.push_back("must be a list of [x, y] points (got " + describe(n) + ")");
        break;
      }
      if (n.size() < f.min_items) {
        out.push_back("must have at least " + std::to_string(f.min_items) + " vertices (got " +
                      std::to_string(n.size()) + ")");
      }
      for (std::size_t i = 0; i < n.size(); ++i) {
        if (auto e = check_pair(f, n[i], "vertex " + std::to_string(i + 1) + ": ")) out.push_back(*e);
      }
      break;
    case VType::group:
      break;
  }
  if (out.empty() && f.extra_check) {
    if (auto e = f.extra_check(n)) out.push_back(*e);
  }
  return out;
}

// ------------------------------------------------------------------ the loader

class Loader {
 public:
  Loader(std::string source, std::vector<std::string> overrides)
      : source_(std::move(source)), override_texts_(std::move(overrides)) {}

  LoadResult run(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      fail_at(e.mark.line >= 0 ? e.mark.line + 1 : 1, "", "syntax error: " + e.msg);
      return finish();
    }
    if (root.IsNull() || !root.IsDefined()) {
      root = YAML::Node(YAML::NodeType::Map);
      if (override_texts_.empty()) {
        fail_at(1, "", "the case file is empty");
        return finish();
      }
    }
    if (!root.IsMap()) {
      fail_at(root.Mark().line + 1, "", "a case file is a map of keys (name, kind, dem, lbm, ...)");
      return finish();
    }
    apply_overrides(root);
    walk(root, "");
    const auto kind = known_kind();
    check_required(kind);

    Case c;
    convert(c, kind);
    if (kind) cross_checks(c, *kind);
    if (!diagnostics_.empty()) return finish();
    LoadResult r;
    r.value = std::move(c);
    return r;
  }

 private:
  std::string source_;
  std::vector<std::string> override_texts_;
  std::map<std::string, std::string> overridden_;  // path -> "--set KEY=VALUE"
  std::vector<std::pair<std::size_t, Diagnostic>> found_;  // (sort order, diagnostic)
  std::vector<Diagnostic> diagnostics_;
  std::map<std::string, int> line_;                 // path -> line of its key
  std::map<std::string, YAML::Node> nodes_;         // path -> value node
  std::set<std::string> bad_;                       // paths whose value was rejected
  std::size_t order_ = 0;

  LoadResult finish() {
    std::stable_sort(found_.begin(), found_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    diagnostics_.clear();
    for (auto& d : found_) diagnostics_.push_back(std::move(d.second));
    LoadResult r;
    r.diagnostics = diagnostics_;
    return r;
  }

  // Overrides sort first (in command-line order), then file problems by line.
  void add(std::size_t sort_key, Diagnostic d) {
    found_.emplace_back(sort_key, std::move(d));
    diagnostics_.push_back(found_.back().second);
  }

  void fail_at(int line, const std::string& key, const std::string& message) {
    add(static_cast<std::size_t>(line) * 1000 + (order_++ % 1000) + 1000000,
        Diagnostic{source_ + ":" + std::to_string(line), key, message});
  }

  void fail_override(std::size_t i, const std::string& key, const std::string& message) {
    add(i, Diagnostic{"--set " + override_texts_[i], key, message});
  }

  // Where a problem with `path` is reported: its override, else its line (or
  // the line of its nearest ancestor present in the file, else line 1).
  void fail(const std::string& path, const std::string& message) {
    for (std::string p = path; !p.empty(); p = parent_of(p)) {
      auto o = overridden_.find(p);
      if (o != overridden_.end()) {
        const auto i = static_cast<std::size_t>(
            std::find(override_texts_.begin(), override_texts_.end(), o->second) - override_texts_.begin());
        fail_override(i, path, message);
        return;
      }
    }
    for (std::string p = path; !p.empty(); p = parent_of(p)) {
      auto l = line_.find(p);
      if (l != line_.end() && l->second > 0) {
        fail_at(l->second, path, message);
        return;
      }
    }
    fail_at(1, path, message);
  }

  std::string suggestion(const std::string& path) const {
    const std::string parent = parent_of(path);
    const std::string name = last_of(path);
    std::string best;
    std::size_t best_d = std::string::npos;
    for (const auto& f : schema().fields) {
      if (parent_of(f.path) != parent) continue;
      const auto d = edit_distance(name, last_of(f.path));
      if (d < best_d) {
        best_d = d;
        best = f.path;
      }
    }
    if (!best.empty() && best_d <= std::max<std::size_t>(2, name.size() / 3)) {
      return " (did you mean '" + best + "'?)";
    }
    for (const auto& f : schema().fields) {  // the right name in another block
      if (last_of(f.path) == name) return " (did you mean '" + f.path + "'?)";
    }
    return {};
  }

  static bool valid_path(const std::string& key) {
    if (key.empty() || key.front() == '.' || key.back() == '.') return false;
    if (key.find("..") != std::string::npos) return false;
    return std::all_of(key.begin(), key.end(), [](unsigned char ch) {
      return std::isalnum(ch) || ch == '_' || ch == '.';
    });
  }

  void apply_overrides(YAML::Node& root) {
    for (std::size_t i = 0; i < override_texts_.size(); ++i) {
      const std::string& text = override_texts_[i];
      const auto eq = text.find('=');
      if (eq == std::string::npos) {
        fail_override(i, "", "expected KEY=VALUE");
        continue;
      }
      const std::string key = text.substr(0, eq);
      const std::string value_text = text.substr(eq + 1);
      if (!valid_path(key)) {
        fail_override(i, "", "'" + key + "' is not a dotted key such as lbm.tau");
        continue;
      }
      if (!schema().find(key)) {
        fail_override(i, key, "unknown key" + suggestion(key));
        continue;
      }
      if (value_text.empty()) {
        fail_override(i, key, "no value after '=' (use ~ to drop the key and use its default)");
        continue;
      }
      YAML::Node value;
      try {
        value = YAML::Load(value_text);
      } catch (const YAML::ParserException& e) {
        fail_override(i, key, "value does not parse as YAML: " + e.msg);
        continue;
      }
      // Walk down, creating maps where the path is new.
      std::vector<std::string> parts;
      {
        std::stringstream ss(key);
        std::string part;
        while (std::getline(ss, part, '.')) parts.push_back(part);
      }
      YAML::Node cur = root;
      bool ok = true;
      std::string walked;
      for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        walked += (k ? "." : "") + parts[k];
        YAML::Node next = cur[parts[k]];
        if (!next.IsDefined() || next.IsNull()) {
          if (value.IsNull()) {  // removing below a block that is not there: nothing to do
            ok = false;
            break;
          }
          cur[parts[k]] = YAML::Node(YAML::NodeType::Map);
          next = cur[parts[k]];
        } else if (!next.IsMap()) {
          fail_override(i, walked, "is not a map in the case file, cannot set '" + key + "'");
          ok = false;
          break;
        }
        cur.reset(next);
      }
      if (!ok) continue;
      if (value.IsNull()) {
        cur.remove(parts.back());
      } else {
        cur[parts.back()] = value;
      }
      overridden_[key] = text;
    }
  }

  void walk(const YAML::Node& map, const std::string& prefix) {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node k = it->first;  // copies: the iterator's proxy is a temporary
      const YAML::Node v = it->second;
      const int line = k.Mark().line >= 0 ? k.Mark().line + 1 : 0;
      if (!k.IsScalar()) {
        fail_at(line > 0 ? line : 1, prefix, "keys must be plain names");
        continue;
      }
      const std::string path = prefix.empty() ? k.Scalar() : prefix + "." + k.Scalar();
      if (line > 0) line_[path] = line;
      if (!seen.insert(k.Scalar()).second) {
        fail(path, "appears twice");
        continue;
      }
      const Field* f = schema().find(path);
      if (!f) {
        fail(path, "unknown key" + suggestion(path));
        continue;
      }
      nodes_[path] = v;
      if (f->type == VType::group) {
        if (v.IsNull()) continue;  // "dem:" with nothing below: all defaults
        if (!v.IsMap()) {
          fail(path, "must be a map of keys (got " + describe(v) + ")");
          bad_.insert(path);
          continue;
        }
        walk(v, path);
        if (f->exactly_one && v.size() != 1) {
          std::string names;
          for (const auto& g : schema().fields) {
            if (parent_of(g.path) == path) names += (names.empty() ? "" : ", ") + last_of(g.path);
          }
          fail(path, "must have exactly one of " + names + " (got " + std::to_string(v.size()) + ")");
          bad_.insert(path);
        }
      } else {
        const auto problems = check_leaf(*f, v);
        for (const auto& p : problems) fail(path, p);
        if (!problems.empty()) bad_.insert(path);
      }
    }
  }

  bool present(const std::string& path) const { return nodes_.count(path) > 0; }

  std::optional<Kind> known_kind() const {
    auto it = nodes_.find("kind");
    if (it == nodes_.end() || bad_.count("kind")) return std::nullopt;
    return kind_from_string(it->second.Scalar());
  }

  // Is the block at `path` filled in for this case (its members get values)?
  bool in_use(const std::string& path, std::optional<Kind> kind) const {
    if (path.empty()) return true;
    const Field* f = schema().find(path);
    if (!f) return false;
    if (f->kind_block) return (kind && *kind == *f->kind_block) || present(path);
    if (f->optional_block) return present(path) && in_use(parent_of(path), kind);
    return in_use(parent_of(path), kind);
  }

  void check_required(std::optional<Kind> kind) {
    for (const auto& f : schema().fields) {
      if (f.type == VType::group || f.required_kinds == 0 || present(f.path)) continue;
      const bool always = f.required_kinds == kAllKinds;
      if (!always && !kind) continue;
      if (!always && !(f.required_kinds & bit(*kind))) continue;
      if (!in_use(parent_of(f.path), kind)) continue;
      std::string why;
      if (!always) {
        why = "required for kind " + std::string(to_string(*kind));
      } else if (schema().find(parent_of(f.path)) && schema().find(parent_of(f.path))->optional_block) {
        why = "required when " + parent_of(f.path) + " is given";
      } else {
        why = "required";
      }
      fail(f.path, "missing: " + why);
    }
  }

  bool ancestors_engaged(const Case& c, const std::string& path) const {
    for (std::string p = parent_of(path); !p.empty(); p = parent_of(p)) {
      const Field* g = schema().find(p);
      if (g && !g->engaged(c)) return false;
      if (bad_.count(p)) return false;
    }
    return true;
  }

  void convert(Case& c, std::optional<Kind> kind) {
    for (const auto& f : schema().fields) {
      if (f.type == VType::group) {
        if ((f.optional_block || f.kind_block) && in_use(f.path, kind) && ancestors_engaged(c, f.path)) {
          f.engage(c);
        }
        continue;
      }
      if (!present(f.path) || bad_.count(f.path) || !ancestors_engaged(c, f.path)) continue;
      f.set(c, nodes_.at(f.path));
    }
    if (c.output.dir.empty() && !c.name.empty()) c.output.dir = "results/" + c.name;
  }

  bool good(std::initializer_list<const char*> paths) const {
    for (const char* p : paths) {
      for (std::string q = p; !q.empty(); q = parent_of(q)) {
        if (bad_.count(q)) return false;
      }
    }
    return true;
  }

  static std::string num(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
  }

  void cross_checks(const Case& c, Kind kind) {
    const auto& d = c.dem;
    if (good({"dem.particles.diameter.min", "dem.particles.diameter.max"}) &&
        d.particles.diameter.max_m < d.particles.diameter.min_m) {
      fail("dem.particles.diameter.max", "must be >= dem.particles.diameter.min (" +
                                             num(d.particles.diameter.min_m) + "), got " +
                                             num(d.particles.diameter.max_m));
    }
    if (good({"dem.specimen.cavity_diameter", "dem.specimen.outer_radius"}) &&
        d.specimen.cavity_diameter_m >= 2.0 * d.specimen.outer_radius_m) {
      fail("dem.specimen.cavity_diameter", "must be smaller than 2 * dem.specimen.outer_radius (" +
                                               num(2.0 * d.specimen.outer_radius_m) + "), got " +
                                               num(d.specimen.cavity_diameter_m));
    }
    // A bond block that names no strength is nearly always an override of
    // dem.bond.model on an unbonded case, which would otherwise bond it at the
    // default strengths without a word.
    if (good({"dem.bond"}) && d.bond && !present("dem.bond.tensile_strength") &&
        !present("dem.bond.shear_strength")) {
      fail("dem.bond", "gives neither tensile_strength nor shear_strength: a bonded case names its bond strength "
                       "(an unbonded case leaves dem.bond out)");
    }
    if (good({"dem.specimen.boundary_speed_limit"}) && d.specimen.boundary_speed_limit_m_s &&
        kind != Kind::sand_production) {
      fail("dem.specimen.boundary_speed_limit", "only for kind sand_production (it limits the ring's boundary load)");
    }
    if (good({"dem.specimen.drill_loose", "dem.bond"}) && d.specimen.drill_loose && !d.bond) {
      fail("dem.specimen.drill_loose", "needs dem.bond: unbonded, every grain at the face is loose");
    }
    if (good({"dem.backend", "dem.liggghts"}) && d.backend == DemBackend::liggghts && !d.liggghts) {
      fail("dem.liggghts.script", "missing: required for dem.backend liggghts");
    }
    // What LIGGGHTS-PUBLIC cannot do is refused here, before any process starts.
    if (good({"dem.backend"}) && d.backend == DemBackend::liggghts) {
      if (good({"dem.bond"}) && d.bond)
        fail("dem.bond", "not available with dem.backend liggghts: LIGGGHTS-PUBLIC has no breakable bond model "
                         "(leave dem.bond out, or use dem.backend native)");
      if (good({"dem.specimen.boundary_speed_limit"}) && d.specimen.boundary_speed_limit_m_s)
        fail("dem.specimen.boundary_speed_limit", "not available with dem.backend liggghts (native only)");
      if (good({"dem.particles.shape"}) && d.particles.shape.type != ShapeType::circle)
        fail("dem.particles.shape", "must be {circle: true} with dem.backend liggghts (its grains are spheres)");
      if (kind == Kind::biaxial || kind == Kind::ucs)
        fail("dem.backend", std::string("liggghts is not available for kind ") + std::string(to_string(kind)) +
                                " (rectangle specimens between walls are native only)");
    }
    if (good({"schedule.confining_stress"})) {
      const auto& s = c.schedule.confining_stress_pa;
      for (std::size_t i = 1; i < s.size(); ++i) {
        if (!(s[i] > s[i - 1])) {
          fail("schedule.confining_stress", "must increase from one stage to the next (item " +
                                                std::to_string(i + 1) + " is " + num(s[i]) + ")");
          break;
        }
      }
    }
    if (kind == Kind::sedimentation && c.sedimentation) {
      if (good({"dem.particles.count"}) && d.particles.count != 1) {
        fail("dem.particles.count", "must be 1 for kind sedimentation (got " +
                                        std::to_string(d.particles.count) + ")");
      }
      if (good({"dem.particles.diameter"}) && d.particles.diameter.min_m != d.particles.diameter.max_m) {
        fail("dem.particles.diameter", "min and max must be equal for kind sedimentation");
      }
      const auto& s = *c.sedimentation;
      if (good({"sedimentation.start", "sedimentation.container"}) &&
          !(s.start_m[0] > 0 && s.start_m[0] < s.container_m[0] && s.start_m[1] > 0 &&
            s.start_m[1] < s.container_m[1])) {
        fail("sedimentation.start", "must lie inside the container");
      }
    }
    if (kind == Kind::permeability) {
      if (d.particles.layout) {
        if (good({"dem.particles.diameter"}) && d.particles.diameter.min_m != d.particles.diameter.max_m) {
          fail("dem.particles.diameter", "min and max must be equal for a regular array (dem.particles.layout)");
        }
        // The references (Gebart) are for cylinders at their true size.
        if (good({"dem.particles.shape"}) && d.particles.shape.type != ShapeType::circle) {
          fail("dem.particles.shape", "must be {circle: true} for a regular array (dem.particles.layout)");
        }
        if (good({"lbm.hydraulic_radius_multiplier"}) && c.lbm.hydraulic_radius_multiplier != 1.0) {
          fail("lbm.hydraulic_radius_multiplier", "must be 1 for a regular array (dem.particles.layout)");
        }
      } else if (!d.specimen.width_m || !d.specimen.height_m) {
        fail("dem.specimen", "kind permeability needs either dem.particles.layout (a regular array) or "
                             "dem.specimen.width and height (a prepared specimen)");
      }
    }
    if (kind == Kind::sand_production && good({"schedule.cycles_per_stage", "schedule.pressure_ramp"}) &&
        c.schedule.cycles_per_stage < static_cast<std::int64_t>(c.schedule.pressure_ramp_pa.size())) {
      fail("schedule.cycles_per_stage", "must be at least one cycle per pressure_ramp step (" +
                                            std::to_string(c.schedule.pressure_ramp_pa.size()) + ")");
    }
    if (kind == Kind::poiseuille && c.poiseuille &&
        good({"lbm.spacing", "poiseuille.width", "poiseuille.length"})) {
      const double h = c.lbm.spacing_m;
      const auto check_cells = [&](const char* key, double extent, double min_cells) {
        const double n = extent / h;
        const double r = std::round(n);
        if (std::fabs(n - r) > 1e-9 * std::max(1.0, std::fabs(n))) {
          fail("lbm.spacing", std::string(key) + " / lbm.spacing = " + num(n) +
                                  " must be a whole number of cells");
        } else if (r < min_cells) {
          fail("lbm.spacing", std::string(key) + " / lbm.spacing = " + num(r) + " must be at least " +
                                  num(min_cells) + " cells");
        }
      };
      check_cells("poiseuille.width", c.poiseuille->width_m, 3);
      check_cells("poiseuille.length", c.poiseuille->length_m, 2);
    }
  }
};

void assign_path(YAML::Node& root, const std::string& path, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  YAML::Node cur = root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    YAML::Node next = cur[parts[k]];
    if (!next.IsDefined() || !next.IsMap()) {
      cur[parts[k]] = YAML::Node(YAML::NodeType::Map);
      next = cur[parts[k]];
    }
    cur.reset(next);
  }
  cur[parts.back()] = value;
}

std::string type_text(const Field& f) {
  switch (f.type) {
    case VType::group: return "block";
    case VType::number: return "number";
    case VType::integer: return "integer";
    case VType::boolean: return "bool";
    case VType::string: return "string";
    case VType::choice: return "choice";
    case VType::number_list: return "list of numbers";
    case VType::pair: return "[a, b]";
    case VType::vertex_list: return "list of [x, y]";
  }
  return "";
}

std::string inline_yaml(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

}  // namespace

// ------------------------------------------------------------------ public entry points

LoadResult try_parse_case(const std::string& yaml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
  return Loader(source_name, overrides).run(yaml_text);
}

LoadResult try_load_case(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    LoadResult r;
    r.diagnostics.push_back(Diagnostic{path, "", "cannot read the case file"});
    return r;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return try_parse_case(text.str(), path, overrides);
}

Case parse_case(const std::string& yaml_text, const std::string& source_name,
                const std::vector<std::string>& overrides) {
  auto r = try_parse_case(yaml_text, source_name, overrides);
  if (!r.ok()) throw CaseError(std::move(r.diagnostics));
  return std::move(*r.value);
}

Case load_case(const std::string& path, const std::vector<std::string>& overrides) {
  auto r = try_load_case(path, overrides);
  if (!r.ok()) throw CaseError(std::move(r.diagnostics));
  return std::move(*r.value);
}

std::string emit_case_yaml(const Case& c, const std::vector<std::string>& header_comment) {
  YAML::Node root(YAML::NodeType::Map);
  const auto engaged_chain = [&](const std::string& path) {
    for (std::string p = path; !p.empty(); p = parent_of(p)) {
      const Field* g = schema().find(p);
      if (g && g->type == VType::group && !g->engaged(c)) return false;
    }
    return true;
  };
  for (const auto& f : schema().fields) {
    if (!engaged_chain(f.type == VType::group ? f.path : parent_of(f.path))) continue;
    if (f.type == VType::group) {
      if (f.optional_block || f.kind_block) {
        YAML::Node m(YAML::NodeType::Map);
        assign_path(root, f.path, m);  // an engaged block stays, even when empty
      }
      continue;
    }
    YAML::Node v = f.get(c);
    if (v.IsDefined() && !v.IsNull()) assign_path(root, f.path, v);  // null: not set, nothing to write
  }
  YAML::Emitter out;
  out << root;
  std::string text;
  for (const auto& line : header_comment) text += "# " + line + "\n";
  text += out.c_str();
  text += "\n";
  return text;
}

std::string output_dir_of(const Case& c) {
  return c.output.dir.empty() ? "results/" + c.name : c.output.dir;
}

std::string schema_reference() {
  Case ref;
  ref.name = "<name>";
  ref.output.dir = "results/<name>";
  for (const auto& f : schema().fields) {
    if (f.type == VType::group && f.engage) f.engage(ref);
  }
  std::string s = "| key | type | unit | default | allowed | required for |\n|---|---|---|---|---|---|\n";
  for (const auto& f : schema().fields) {
    if (f.type == VType::group) continue;
    std::string def;
    if (f.path == "dem.particles.shape.polygon") def = "8";
    else if (f.path.rfind("dem.particles.shape.", 0) == 0) def = "";
    else def = inline_yaml(f.get(ref));
    std::string allowed = range_text(f);
    for (std::size_t i = 0; i < f.choices.size(); ++i) allowed += (i ? " \\| " : "") + f.choices[i];
    std::string req;
    const Field* parent = schema().find(parent_of(f.path));
    if (f.required_kinds == kAllKinds && parent && parent->optional_block) {
      req = "when `" + parent->path + "` is given";
      def.clear();
    } else if (f.required_kinds == kAllKinds) {
      req = "all";
      def.clear();
    } else {
      for (std::size_t k = 0; k < EnumNames<Kind>::names.size(); ++k) {
        if (f.required_kinds & (1u << k)) req += (req.empty() ? "" : ", ") + std::string(EnumNames<Kind>::names[k]);
      }
    }
    s += "| `" + f.path + "` | " + type_text(f) + " | " + f.unit + " | " + (def.empty() ? "—" : "`" + def + "`") +
         " | " + allowed + " | " + req + " |\n";
  }
  return s;
}

}  // namespace bdl::orchestrator
