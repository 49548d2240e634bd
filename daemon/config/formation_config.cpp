#include "daemon/config/formation_config.hpp"

#include <numbers>
#include <stdexcept>

#include "daemon/config/toml_checker.hpp"
#include "sim/common/units.hpp"

namespace hilstation::daemon {

namespace {

using controllers::FormationDisturbance;
using controllers::GainProfile;
using controllers::Table3_2Reading;


void read_session(TomlChecker& t, FormationConfig& c) {
  t.session_kind_is("formation", "a formation study");
  t.session_name(c.name);
  t.string("session", "title", c.title);
  t.choice<FormationLawChoice>("session", "law", c.law,
                               {{"asmc", FormationLawChoice::Asmc},
                                {"antsmc", FormationLawChoice::Antsmc},
                                {"case1", FormationLawChoice::CaseI},
                                {"case2", FormationLawChoice::CaseII},
                                {"none", FormationLawChoice::None}});
  t.choice<GainProfile>("session", "profile", c.profile,
                        {{"lab", GainProfile::lab}, {"thesis", GainProfile::thesis}});
  t.choice<Table3_2Reading>("session", "reading", c.reading,
                            {{"corrected", Table3_2Reading::Corrected},
                             {"printed", Table3_2Reading::Printed}});
  t.boolean("session", "reference_feedforward", c.reference_feedforward);
  t.number("session", "duration_orbits", c.scenario.duration_orbits, 0.001, 100.0, "orbits");
  t.number("session", "step_s", c.scenario.step_s, 1e-3, 10.0, "s");
  t.number("session", "record_interval_s", c.record_interval_s, 1e-3, 3600.0, "s");
  t.check(c.record_interval_s >= c.scenario.step_s, "session", "record_interval_s",
          "session.record_interval_s must be at least session.step_s (one row per step)");
}

void read_orbit(TomlChecker& t, FormationConfig& c) {
  sim::LeaderOrbit& orbit = c.scenario.orbit;
  double radius_km = orbit.perigee_radius_m / 1000.0;
  double inclination_deg = orbit.inclination_rad * sim::kRadToDeg;
  t.number("orbit", "perigee_radius_km", radius_km, 6478.0, 50000.0, "km");
  t.number("orbit", "eccentricity", orbit.eccentricity, 0.0, 0.9);
  t.number("orbit", "inclination_deg", inclination_deg, 0.0, 180.0, "deg");
  orbit.perigee_radius_m = radius_km * 1000.0;
  orbit.inclination_rad = inclination_deg * sim::kDegToRad;
}

void read_formation(TomlChecker& t, FormationConfig& c) {
  std::vector<std::string> shapes;
  std::vector<double> radii_m;
  for (const sim::FormationGeometry& g : c.scenario.geometries) {
    shapes.emplace_back(g.shape == sim::FormationShape::ProjectedCircular ? "pcf" : "cf");
    radii_m.push_back(g.radius_m);
  }
  std::vector<double> start_orbits = c.scenario.start_orbits;
  double phase_deg = c.scenario.geometries.front().phase_rad * sim::kRadToDeg;
  t.strings("formation", "shapes", shapes, "each pcf or cf");
  const bool shapes_given = t.find("formation", "shapes") != nullptr;
  t.numbers("formation", "radii_m", radii_m, 1.0, 1e6, 1, 16);
  t.numbers("formation", "start_orbits", start_orbits, 0.0, 100.0, 1, 16);
  t.number("formation", "phase_deg", phase_deg, -360.0, 360.0, "deg");
  bool ok = shapes.size() == radii_m.size() && shapes.size() == start_orbits.size();
  t.check(ok, "formation", shapes_given ? "shapes" : "radii_m",
          "formation.shapes, radii_m and start_orbits must have the same length (one entry per "
          "step of the reconfiguration schedule)");
  t.check(start_orbits.front() == 0.0, "formation", "start_orbits",
          "formation.start_orbits must start with 0 (the first geometry holds from t = 0)");
  for (std::size_t k = 1; k < start_orbits.size(); ++k) {
    ok = ok && start_orbits[k] > start_orbits[k - 1];
  }
  t.check(ok || shapes.size() != start_orbits.size(), "formation", "start_orbits",
          "formation.start_orbits must increase");
  c.scenario.geometries.clear();
  for (const std::string& shape : shapes) {
    const bool pcf = shape == "pcf";
    t.check(pcf || shape == "cf", "formation", "shapes",
            "formation.shapes entry \"" + shape + "\" is not allowed (allowed: pcf, cf)");
    c.scenario.geometries.push_back(
        {pcf ? sim::FormationShape::ProjectedCircular : sim::FormationShape::Circular, 0.0,
         phase_deg * sim::kDegToRad});
  }
  for (std::size_t k = 0; k < c.scenario.geometries.size() && k < radii_m.size(); ++k) {
    c.scenario.geometries[k].radius_m = radii_m[k];
  }
  c.scenario.start_orbits = start_orbits;
  if (!ok) {  // keep the scenario consistent while the errors are collected
    c.scenario.geometries.resize(1);
    c.scenario.start_orbits = {0.0};
  }
}

void read_initial_and_plant(TomlChecker& t, FormationConfig& c) {
  std::array<double, 3> offset_m = {c.scenario.initial_offset[0], c.scenario.initial_offset[1],
                                    c.scenario.initial_offset[2]};
  bool at_leader = c.scenario.initial_state.has_value();
  t.vector("initial", "offset_m", offset_m, -1e6, 1e6);
  t.boolean("initial", "at_leader", at_leader);
  c.scenario.initial_offset.head<3>() = Eigen::Vector3d(offset_m[0], offset_m[1], offset_m[2]);
  if (at_leader) c.scenario.initial_state = sim::RelativeState::Zero();

  t.choice<FormationDisturbance>("disturbance", "model", c.scenario.disturbance,
                                 {{"none", FormationDisturbance::None},
                                  {"sinusoidal", FormationDisturbance::Sinusoidal},
                                  {"j2", FormationDisturbance::DifferentialJ2}});
  t.number("thrusters", "limit_N", c.thrust_limit_N, 1e-6, 10.0, "N");
  t.number("thrusters", "mass_kg", c.scenario.follower_mass_kg, 0.1, 1e4, "kg");

  t.number("metrics", "steady_state_from_orbits", c.scenario.steady_state_from_orbits, 0.0,
           100.0, "orbits");
  t.check(c.scenario.steady_state_from_orbits < c.scenario.duration_orbits, "metrics",
          "steady_state_from_orbits",
          "metrics.steady_state_from_orbits must be below session.duration_orbits");
  t.number("metrics", "converged_band_m", c.converged_band_m, 1e-9, 1e6, "m");
}

void read_faults(TomlChecker& t, FormationConfig& c) {
  std::vector<std::string> texts = fault_texts(c.faults);
  t.strings("faults", "thrusters", texts, "thrusterN:KIND[=VALUE]@START[-END], seconds");
  if (t.writing()) return;
  c.faults.clear();
  for (const std::string& text : texts) {
    try {
      const FaultSpec fault = parse_fault_spec(text);
      t.check(fault.target == FaultTarget::Thruster, "faults", "thrusters",
              "faults.thrusters: \"" + text + "\" is not a thruster fault (thruster1..thruster3)");
      if (fault.target == FaultTarget::Thruster) c.faults.push_back(fault);
    } catch (const std::invalid_argument& e) {
      t.check(false, "faults", "thrusters", std::string("faults.thrusters: ") + e.what());
    }
  }
}

}  // namespace

std::string_view to_string(FormationLawChoice law) noexcept {
  switch (law) {
    case FormationLawChoice::Asmc: return "asmc";
    case FormationLawChoice::Antsmc: return "antsmc";
    case FormationLawChoice::CaseI: return "case1";
    case FormationLawChoice::CaseII: return "case2";
    case FormationLawChoice::None: return "none";
  }
  return "unknown";
}

namespace {

// Every key of a formation study file, read into `c` or written from it (TomlChecker::writer()).
void formation_keys(TomlChecker& t, FormationConfig& c) {
  read_session(t, c);
  read_orbit(t, c);
  read_formation(t, c);
  read_initial_and_plant(t, c);
  read_faults(t, c);
}

}  // namespace

FormationConfig load_formation_config(const std::filesystem::path& path) {
  const toml::table root = parse_toml_file(path);
  FormationConfig c;
  c.source = path;
  c.name = path.stem().string();
  c.title = c.name;
  TomlChecker t(path, root);
  formation_keys(t, c);
  t.reject_unknown();
  t.throw_if_errors();
  return c;
}

std::string formation_config_toml(const FormationConfig& c) {
  TomlChecker t = TomlChecker::writer();
  FormationConfig copy = c;
  formation_keys(t, copy);
  return t.written_text();
}

std::vector<controllers::ThrusterFault> thruster_faults(const std::vector<FaultSpec>& faults) {
  std::vector<controllers::ThrusterFault> out;
  for (const FaultSpec& f : faults) {
    if (f.target != FaultTarget::Thruster) {
      throw std::invalid_argument("fault \"" + f.text + "\": a formation study has thrusters "
                                  "only (thruster1..thruster3:scale=G, stuck or float)");
    }
    controllers::ThrusterFault t;
    t.axis = f.channel - 1;
    t.start_s = f.start_s;
    t.end_s = f.end_s;
    t.kind = f.kind == FaultKind::Scale   ? controllers::ThrusterFaultKind::LossOfEffectiveness
             : f.kind == FaultKind::Stuck ? controllers::ThrusterFaultKind::LockInPlace
                                          : controllers::ThrusterFaultKind::Float;
    t.effectiveness = f.kind == FaultKind::Scale ? f.value : 1.0;
    out.push_back(t);
  }
  return out;
}

}  // namespace hilstation::daemon
