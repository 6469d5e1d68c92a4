// The coopmanip Python module's native part: bindings of the library, nothing of its own. Values cross as
// numpy arrays and Python dicts; settings as the same "path=value" text --set takes (a Python value written
// as YAML); errors as coopmanip.InputError / coopmanip.GraspError with the library's one-line messages.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "coopmanip/grasp/grasp_error.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"
#include "coopmanip/grasp/mobility.hpp"
#include "coopmanip/run/session.hpp"
#include "io/input_error.hpp"
#include "io/live_setting.hpp"
#include "io/run_record.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "io/signal_schema.hpp"
#include "io/study.hpp"
#include "io/study_run.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace coopmanip;

namespace {

// Where the models and scenarios are: $COOPMANIP_DATA_DIR, else what the package found installed beside it
// (set_data_dir), else the source tree it was built from.
std::string& dataDir() {
  static std::string dir = COOPMANIP_DATA_DIR;
  return dir;
}

std::string defaultScenario() {
  const char* env = std::getenv("COOPMANIP_DATA_DIR");
  return (fs::path(env && *env ? env : dataDir()) / "scenarios" / "two_puma_box.yaml").string();
}

// A Python value as YAML flow text: what --set takes after the '='.
std::string yamlText(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  if (py::hasattr(v, "tolist")) return yamlText(v.attr("tolist")());  // numpy arrays and scalars
  if (py::isinstance<py::sequence>(v)) {
    std::string out = "[";
    bool first = true;
    for (const py::handle item : v.cast<py::sequence>()) {
      if (!first) out += ", ";
      out += yamlText(item);
      first = false;
    }
    return out + "]";
  }
  throw io::InputError("python", 0, "",
                       "expected a number, a string, a bool or a list as a setting's value, got " +
                           py::repr(v).cast<std::string>());
}

std::vector<std::string> assignments(const py::dict& overrides) {
  std::vector<std::string> out;
  for (const auto& [key, value] : overrides)
    out.push_back(py::str(key).cast<std::string>() + "=" + yamlText(value));
  return out;
}

io::Scenario loadScenario(const std::optional<std::string>& scenario, const py::dict& overrides,
                          std::optional<double> duration) {
  io::Scenario s = io::loadScenario(scenario.value_or(defaultScenario()), assignments(overrides));
  if (duration) {
    if (!(*duration > 0.0))
      throw io::InputError("python", 0, "duration",
                           "expected a number of seconds > 0, got " + std::to_string(*duration));
    s.duration = *duration;
  }
  return s;
}

py::object jsonLoads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// One cycle's signals by name: a run's own as an array of its columns (time and mode as numbers), an arm's,
// grasp's or member's as a list with one array each.
py::dict signals(const io::SignalSchema& schema, const double* row) {
  py::dict out;
  for (const io::Signal& s : schema.signals()) {
    py::array_t<double> values(static_cast<py::ssize_t>(s.columns.size()));
    std::copy(row + s.offset, row + s.offset + s.columns.size(), values.mutable_data());
    if (s.index < 0) {
      if (s.columns.size() == 1)
        out[s.name.c_str()] = py::float_(row[s.offset]);
      else
        out[s.name.c_str()] = values;
    } else {
      if (!out.contains(s.name.c_str())) out[s.name.c_str()] = py::list();
      out[s.name.c_str()].cast<py::list>().append(values);
    }
  }
  return out;
}

// A live simulation of a scenario, stepped from Python.
class Simulation {
 public:
  Simulation(const std::optional<std::string>& scenario, const py::dict& overrides)
      : scenario_(loadScenario(scenario, overrides, std::nullopt)),
        model_(std::make_unique<sim::LoopModel>(scenario_.loop)),
        session_(std::make_unique<run::Session>(*model_, scenario_.setpoint, scenario_.duration)),
        schema_(io::SignalSchema::of(*model_)),
        row_(schema_.width(), 0.0) {
    schema_.fill(session_->sample(), row_.data());
  }

  void reset() {
    session_->reset(scenario_.setpoint);
    schema_.fill(session_->sample(), row_.data());
  }

  // Steps n control cycles with the GIL released; returns the safety events that latched meanwhile.
  py::list step(long n) {
    if (n < 0)
      throw io::InputError("python", 0, "n", "expected a number of cycles >= 0, got " + std::to_string(n));
    const std::size_t before = run().events().size();
    {
      py::gil_scoped_release release;
      session_->advance(n);
      schema_.fill(session_->sample(), row_.data());
    }
    py::list events;
    for (std::size_t i = before; i < run().events().size(); ++i) {
      const control::SafetyEvent& e = run().events()[i];
      py::dict d;
      d["t"] = e.t;
      d["kind"] = std::string(control::safetyKindName(e.kind));
      d["message"] = e.message;
      events.append(d);
    }
    return events;
  }

  py::dict state() const { return signals(schema_, row_.data()); }
  py::dict row() const {
    py::dict out;
    for (std::size_t c = 0; c < schema_.width(); ++c) out[schema_.columns()[c].c_str()] = row_[c];
    return out;
  }

  void set(const std::string& path, const py::handle& value) {
    const std::string assignment = path + "=" + yamlText(value);
    io::checkLiveSetting(scenario_, assignment, "set");  // what the page and Redis may change, checked alike
    io::applyLiveSetting(scenario_, session_->current().data(), assignment, run().time());
  }

  double time() const { return run().time(); }
  long cycles() const { return run().cycles(); }
  double duration() const { return scenario_.duration; }
  const std::vector<std::string>& columns() const { return schema_.columns(); }
  const std::vector<std::string>& arms() const { return schema_.armNames(); }

 private:
  io::Scenario scenario_;
  std::unique_ptr<sim::LoopModel> model_;
  const run::Run& run() const { return session_->current(); }

  std::unique_ptr<run::Session> session_;
  io::SignalSchema schema_;
  std::vector<double> row_;
};

// Each logged cycle's row (run.log_rate, run.log_signals) into an array of rows x columns.
struct LogRows : run::Observer {
  const io::SignalSchema& cell;
  const io::LogSelection& selection;
  double* out;
  std::vector<double> row;
  LogRows(const io::SignalSchema& c, const io::LogSelection& s, double* o) : cell(c), selection(s), out(o), row(c.width()) {}
  void stepped(run::Session& session, const control::SafetyEvent*) override {
    const long cycle = session.current().cycles() - 1;
    if (!selection.keeps(cycle)) return;
    selection.rowOf(cell, session.sample(), row.data(),
                    out + cycle / selection.every * static_cast<long>(selection.schema.width()));
  }
};

// A whole run: (summary.json's text, the log's columns, the log as a rows x columns array).
py::tuple runScenario(const std::optional<std::string>& scenario, const py::dict& overrides,
                      std::optional<double> duration) {
  const io::Scenario s = loadScenario(scenario, overrides, duration);
  const sim::LoopModel model(s.loop);
  run::Session session(model, s.setpoint, s.duration);
  io::RunRecord record("", session.current(), s.name, s.log);  // the summary; the log goes to the array
  const io::LogSelection& selection = record.logSelection();
  py::array_t<double> log({static_cast<py::ssize_t>(selection.rowsOf(session.current().totalCycles())),
                           static_cast<py::ssize_t>(selection.schema.width())});
  LogRows rows(record.schema(), selection, log.mutable_data());
  session.observe(record);
  session.observe(rows);
  std::string json;
  {
    py::gil_scoped_release release;
    session.run();
    json = record.json();
  }
  return py::make_tuple(jsonLoads(json), selection.schema.columns(), log);
}

// A log file read back, whatever its format: (its columns, its rows x columns array; the mode as a number).
py::tuple readLogFile(const std::string& path) {
  io::LogTable table = io::readLog(path);
  py::array_t<double> values({static_cast<py::ssize_t>(table.rows()), static_cast<py::ssize_t>(table.columns.size())});
  std::copy(table.values.begin(), table.values.end(), values.mutable_data());
  return py::make_tuple(table.columns, values);
}

using Grasp = grasp::GraspMatrix<grasp::kDynamic>;
using Types = grasp::GraspTypes<grasp::kDynamic>;

// (N, 3) rows, one per grasp, as the library's 3 x N columns.
Types::Points pointsOf(const Eigen::MatrixXd& rows, const char* what) {
  if (rows.cols() != 3 || rows.rows() < 2)
    throw grasp::GraspError(std::string(what) + ": expected an (N, 3) array, one row per grasp, N >= 2");
  return rows.transpose();
}

Grasp makeGrasp(const Eigen::MatrixXd& points, const std::optional<Eigen::Vector3d>& reference,
                const std::optional<Eigen::MatrixXd>& z_axes, const std::optional<Eigen::MatrixXi>& members) {
  grasp::GraspLayout<grasp::kDynamic> layout;
  layout.p_W = pointsOf(points, "points");
  layout.p_WO = reference;
  if (z_axes) layout.z_W = pointsOf(*z_axes, "z_axes");
  if (members) {
    if (members->cols() != 2)
      throw grasp::GraspError("members: expected an (M, 2) array of 0-based grasp pairs");
    layout.members = members->transpose();
  }
  return Grasp(layout);
}

Eigen::MatrixXd stackedRows(const Types::Stacked& v) {  // 3N stacked -> (N, 3)
  return Eigen::Map<const Eigen::MatrixXd>(v.data(), 3, v.size() / 3).transpose();
}

Types::Stacked stackedOf(const Eigen::MatrixXd& rows, int n, const char* what) {
  if (rows.rows() != n || rows.cols() != 3)
    throw grasp::GraspError(std::string(what) +
                            ": expected an (N, 3) array, one row per grasp, N = " + std::to_string(n));
  const Eigen::MatrixXd cols = rows.transpose();
  return Eigen::Map<const Eigen::VectorXd>(cols.data(), cols.size());
}

py::dict caseDict(const io::CaseResult& r) {
  py::dict d;
  d["index"] = r.index;
  d["status"] = r.status;
  d["message"] = r.message;
  d["wall_s"] = r.wall_s;
  d["figures"] = r.figures;
  d["stopped"] = r.stopped;
  return d;
}

io::CaseResult caseOf(const py::dict& d) {
  io::CaseResult r;
  r.index = d["index"].cast<long>();
  r.status = d["status"].cast<std::string>();
  r.message = d["message"].cast<std::string>();
  r.wall_s = d["wall_s"].cast<double>();
  r.figures = d["figures"].cast<std::vector<std::pair<std::string, std::string>>>();
  return r;
}

}  // namespace

namespace {

void bindSimulation(py::module_& m) {
  py::class_<Simulation>(m, "Simulation")
      .def(py::init<const std::optional<std::string>&, const py::dict&>(), py::arg("scenario") = py::none(),
           py::arg("overrides") = py::dict())
      .def("reset", &Simulation::reset)
      .def("step", &Simulation::step, py::arg("n") = 1)
      .def("state", &Simulation::state)
      .def("row", &Simulation::row)
      .def("set", &Simulation::set, py::arg("path"), py::arg("value"))
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("cycles", &Simulation::cycles)
      .def_property_readonly("duration", &Simulation::duration)
      .def_property_readonly("columns", &Simulation::columns)
      .def_property_readonly("arms", &Simulation::arms);
}

void bindGrasp(py::module_& m) {
  py::class_<Grasp>(m, "GraspMatrix")
      .def(py::init(&makeGrasp), py::arg("points"), py::arg("reference") = py::none(),
           py::arg("z_axes") = py::none(), py::arg("members") = py::none())
      .def_property_readonly("n", &Grasp::graspCount)
      .def_property_readonly("members",
                             [](const Grasp& g) { return Eigen::MatrixXi(g.members().transpose()); })
      .def_property_readonly("reference", [](const Grasp& g) { return Eigen::Vector3d(g.reference()); })
      .def_property_readonly("G", &Grasp::G)
      .def_property_readonly("W", &Grasp::W)
      .def_property_readonly("Wf", &Grasp::Wf)
      .def_property_readonly("Wm", &Grasp::Wm)
      .def_property_readonly("E", &Grasp::E)
      .def_property_readonly("Ebar", &Grasp::Ebar)
      .def_property_readonly("Itilde", &Grasp::Itilde)
      .def(
          "solve",
          [](const Grasp& g, const Eigen::Matrix<double, 6, 1>& resultant, const Eigen::VectorXd& tensions,
             const Eigen::VectorXd& moments) {
            if (tensions.size() != g.memberCount() || moments.size() != g.internalMomentCount())
              throw grasp::GraspError("solve: expected " + std::to_string(g.memberCount()) +
                                      " tensions and " + std::to_string(g.internalMomentCount()) +
                                      " internal moments");
            Types::Stacked f, mo;
            g.solve(resultant, tensions, moments, f, mo);
            return py::make_tuple(stackedRows(f), stackedRows(mo));
          },
          py::arg("resultant"), py::arg("tensions"), py::arg("moments"))
      .def(
          "decompose",
          [](const Grasp& g, const Eigen::MatrixXd& forces, const Eigen::MatrixXd& moments) {
            Types::Wrench resultant;
            Types::Tensions t;
            Types::InternalMoments tau;
            g.decompose(stackedOf(forces, g.graspCount(), "forces"),
                        stackedOf(moments, g.graspCount(), "moments"), resultant, t, tau);
            return py::make_tuple(Eigen::VectorXd(resultant), Eigen::VectorXd(t), Eigen::VectorXd(tau));
          },
          py::arg("forces"), py::arg("moments"));

  m.def(
      "mobility",
      [](const std::vector<int>& arm_dof) {
        const grasp::Mobility mob = grasp::mobility(arm_dof);
        py::dict d;
        d["total"] = mob.total;
        d["object"] = mob.object;
        d["internal"] = mob.internal;
        d["redundant"] = mob.redundant;
        d["per_arm"] = mob.per_arm;
        return d;
      },
      py::arg("arm_dof"));
}

void bindStudy(py::module_& m) {
  py::class_<io::Study>(m, "Study")
      .def(py::init(&io::loadStudy), py::arg("path"))
      .def_readonly("name", &io::Study::name)
      .def_readonly("source", &io::Study::source)
      .def_readonly("scenario", &io::Study::scenario)
      .def_readonly("duration", &io::Study::duration)
      .def_readonly("fingerprint", &io::Study::fingerprint)
      .def_property_readonly("parameters",
                             [](const io::Study& s) {
                               std::vector<std::string> out;
                               for (const auto& p : s.parameters) out.push_back(p.path);
                               return out;
                             })
      .def("__len__", [](const io::Study& s) { return s.cases.size(); })
      .def(
          "overrides", [](const io::Study& s, long i) { return s.overrides(s.cases.at(i)); }, py::arg("case"))
      .def(
          "run_case",
          [](const io::Study& s, long i, const std::string& log_dir) {
            io::CaseResult r;
            {
              py::gil_scoped_release release;
              r = io::runCase(s, i, log_dir);
            }
            return caseDict(r);
          },
          py::arg("case"), py::arg("log_dir") = "")
      .def(
          "write_results",
          [](const io::Study& s, const std::string& folder, const py::list& results) {
            io::StudyResults table(s, folder);
            for (const py::handle r : results) {
              const io::CaseResult c = caseOf(r.cast<py::dict>());
              if (!table.done(c.index)) table.add(c);
            }
            table.finish();
            return table.path();
          },
          py::arg("folder"), py::arg("results"));
}

}  // namespace

PYBIND11_MODULE(_coopmanip, m) {
  m.doc() = "coopmanip's native part; use the coopmanip package";
  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<grasp::GraspError>(m, "GraspError", PyExc_ValueError);
  py::register_exception<sim::SimError>(m, "SimError", PyExc_RuntimeError);

  m.def("default_scenario", &defaultScenario);
  m.def(
      "set_data_dir", [](const std::string& dir) { dataDir() = dir; }, py::arg("dir"));
  m.def("run_scenario", &runScenario, py::arg("scenario") = py::none(), py::arg("overrides") = py::dict(),
        py::arg("duration") = py::none());
  m.def("read_log", &readLogFile, py::arg("path"));
  bindSimulation(m);
  bindGrasp(m);
  bindStudy(m);
}
