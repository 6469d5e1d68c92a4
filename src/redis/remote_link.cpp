#include "redis/remote_link.hpp"

namespace coopmanip::redis {

namespace {

std::string vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return formatVector(std::span<const double>(v.data(), static_cast<std::size_t>(v.size())));
}

// The value of key i, parsed; the error names the key.
struct Reader {
  const std::vector<std::string>& keys;
  const std::vector<std::optional<std::string>>& values;
  const std::string& at(std::size_t i) const {
    if (!values[i]) throw RedisError(keys[i] + ": missing");
    return *values[i];
  }
  std::vector<double> vector(std::size_t i, std::size_t n) const {
    try {
      return parseVector(at(i), n);
    } catch (const RedisError& e) {
      if (std::string(e.what()).rfind(keys[i], 0) == 0) throw;
      throw RedisError(keys[i] + ": " + e.what() + " (got '" + at(i).substr(0, 60) + "')");
    }
  }
  // n numbers, or [] for none.
  std::vector<double> optionalVector(std::size_t i, std::size_t n) const {
    if (at(i) == "[]") return {};
    try {
      return parseVector(at(i), n);
    } catch (const RedisError& e) {
      throw RedisError(keys[i] + ": " + e.what() + ", or [] for none (got '" + at(i).substr(0, 60) + "')");
    }
  }
  double number(std::size_t i) const {
    try {
      return parseNumber(at(i));
    } catch (const RedisError& e) {
      if (std::string(e.what()).rfind(keys[i], 0) == 0) throw;
      throw RedisError(keys[i] + ": " + e.what() + " (got '" + at(i).substr(0, 60) + "')");
    }
  }
};

Eigen::Vector3d v3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

}  // namespace

RemoteLink::RemoteLink(const std::string& prefix, const io::SignalSchema& cell)
    : keys_(prefix, cell.armNames()),
      members_(cell.members()),
      moments_(static_cast<int>(cell.find("internal_moments.commanded")->columns.size())) {
  const int arms = static_cast<int>(cell.armNames().size());
  for (int i = 0; i < arms; ++i)
    dofs_.push_back(static_cast<int>(cell.find("arm.position", i)->columns.size()));
  // Sensors: time first (a new time is a new message), then per robot q, dq, grasp wrench, wrist reading,
  // then the object.
  sensor_keys_.push_back(keys_.sim_time);
  for (std::size_t i = 0; i < dofs_.size(); ++i) {
    sensor_keys_.push_back(keys_.q[i]);
    sensor_keys_.push_back(keys_.dq[i]);
    sensor_keys_.push_back(keys_.grasp_wrench[i]);
    sensor_keys_.push_back(keys_.wrist_wrench[i]);
  }
  for (const std::string* k :
       {&keys_.position, &keys_.orientation, &keys_.linear_velocity, &keys_.angular_velocity})
    sensor_keys_.push_back(*k);
  command_keys_.push_back(keys_.command_time);
  for (std::size_t i = 0; i < dofs_.size(); ++i) command_keys_.push_back(keys_.torque_command[i]);
  for (const std::string* k :
       {&keys_.command_mode, &keys_.command_desired, &keys_.command_tension, &keys_.command_moments})
    command_keys_.push_back(*k);
}

const std::vector<std::pair<std::string, std::string>>& RemoteLink::sensorPairs(const SensorMessage& m) {
  pairs_.clear();
  pairs_.emplace_back(keys_.sim_time, formatNumber(m.t));
  for (std::size_t i = 0; i < dofs_.size(); ++i) {
    pairs_.emplace_back(keys_.q[i], vec(m.measurement.arms[i].q));
    pairs_.emplace_back(keys_.dq[i], vec(m.measurement.arms[i].qd));
    Eigen::Matrix<double, 6, 1> w;
    w << m.wrenches[i].f_W, m.wrenches[i].m_W;
    pairs_.emplace_back(keys_.grasp_wrench[i], vec(w));
    const control::WristReading& r = m.measurement.wrist[i];
    Eigen::Matrix<double, 6, 1> ft;
    ft << r.force, r.torque;
    pairs_.emplace_back(keys_.wrist_wrench[i], m.measurement.wrist_sensed ? vec(ft) : std::string("[]"));
  }
  const model::ObjectState& o = m.measurement.object;
  const Eigen::Vector4d q(o.q_WO.w(), o.q_WO.x(), o.q_WO.y(), o.q_WO.z());
  pairs_.emplace_back(keys_.position, vec(o.p_WC));
  pairs_.emplace_back(keys_.orientation, vec(q));
  pairs_.emplace_back(keys_.linear_velocity, vec(o.v_WC));
  pairs_.emplace_back(keys_.angular_velocity, vec(o.w_WO));
  return pairs_;
}

std::optional<SensorMessage> RemoteLink::parseSensors(
    const std::vector<std::optional<std::string>>& values) const {
  if (!values[0]) return std::nullopt;  // no simulation has written yet
  const Reader r{sensor_keys_, values};
  SensorMessage m;
  m.t = r.number(0);
  m.measurement.t = m.t;
  std::size_t k = 1;
  m.measurement.wrist_sensed = true;
  for (std::size_t i = 0; i < dofs_.size(); ++i) {
    const auto q = r.vector(k++, dofs_[i]), dq = r.vector(k++, dofs_[i]), w = r.vector(k++, 6);
    const auto ft = r.optionalVector(k++, 6);
    if (ft.empty()) {
      m.measurement.wrist_sensed = false;
    } else {
      m.measurement.wrist[i].force = Eigen::Vector3d(ft[0], ft[1], ft[2]);
      m.measurement.wrist[i].torque = Eigen::Vector3d(ft[3], ft[4], ft[5]);
    }
    m.measurement.arms[i].q = Eigen::Map<const Eigen::VectorXd>(q.data(), dofs_[i]);
    m.measurement.arms[i].qd = Eigen::Map<const Eigen::VectorXd>(dq.data(), dofs_[i]);
    m.wrenches[i].f_W = Eigen::Vector3d(w[0], w[1], w[2]);
    m.wrenches[i].m_W = Eigen::Vector3d(w[3], w[4], w[5]);
  }
  model::ObjectState& o = m.measurement.object;
  o.p_WC = v3(r.vector(k++, 3));
  const auto q = r.vector(k++, 4);
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-3)
    throw RedisError(sensor_keys_[k - 1] + ": not a unit quaternion (norm " + std::to_string(norm) + ")");
  o.q_WO = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  o.v_WC = v3(r.vector(k++, 3));
  o.w_WO = v3(r.vector(k++, 3));
  return m;
}

const std::vector<std::pair<std::string, std::string>>& RemoteLink::commandPairs(const CommandMessage& m) {
  pairs_.clear();
  pairs_.emplace_back(keys_.command_time, formatNumber(m.t));
  for (std::size_t i = 0; i < dofs_.size(); ++i)
    pairs_.emplace_back(keys_.torque_command[i], vec(m.torques[i]));
  pairs_.emplace_back(keys_.command_mode, std::string(control::modeName(m.mode)));
  pairs_.emplace_back(keys_.command_desired, vec(m.desired));
  pairs_.emplace_back(keys_.command_tension,
                      m.tensions.size() == 1 ? formatNumber(m.tensions[0]) : vec(m.tensions));
  pairs_.emplace_back(keys_.command_moments, vec(m.moments));
  return pairs_;
}

std::optional<CommandMessage> RemoteLink::parseCommand(
    const std::vector<std::optional<std::string>>& values) const {
  if (!values[0]) return std::nullopt;
  const Reader r{command_keys_, values};
  CommandMessage m;
  m.t = r.number(0);
  std::size_t k = 1;
  for (std::size_t i = 0; i < dofs_.size(); ++i) {
    const auto tau = r.vector(k++, dofs_[i]);
    m.torques[i] = Eigen::Map<const Eigen::VectorXd>(tau.data(), dofs_[i]);
  }
  const std::string& mode = r.at(k++);
  if (!control::parseMode(mode, m.mode)) {
    std::string expected;
    for (control::Mode each : control::kModes)
      expected += (expected.empty() ? "" : each == control::kModes[std::size(control::kModes) - 1] ? " or " : ", ") +
                  std::string(control::modeName(each));
    throw RedisError(command_keys_[k - 1] + ": expected " + expected + ", got '" + mode + "'");
  }
  m.desired = v3(r.vector(k++, 3));
  if (r.at(k).find('[') == std::string::npos) {
    m.tensions.setConstant(1, r.number(k++));
  } else {
    const auto t = r.vector(k++, members_);
    m.tensions = Eigen::Map<const Eigen::VectorXd>(t.data(), members_);
  }
  const auto mo = r.vector(k++, moments_);
  m.moments = Eigen::Map<const Eigen::VectorXd>(mo.data(), moments_);
  return m;
}

}  // namespace coopmanip::redis
