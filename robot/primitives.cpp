#include "robot/primitives.h"

#include <cmath>
#include <stdexcept>

namespace affctx::arm {
namespace {

void check_options(const PrimitiveOptions& o) {
  const auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) throw std::invalid_argument(std::string("primitive option ") + name + " must be > 0");
  };
  positive(o.approach_height, "approach_height");
  positive(o.lift_height, "lift_height");
  positive(o.strike_height, "strike_height");
  positive(o.slice_length, "slice_length");
  positive(o.tool_clearance, "tool_clearance");
  if (!(std::isfinite(o.scoop_depth) && o.scoop_depth >= 0)) throw std::invalid_argument("primitive option scoop_depth must be >= 0");
  if (!(std::isfinite(o.scoop_drag) && o.scoop_drag >= 0)) throw std::invalid_argument("primitive option scoop_drag must be >= 0");
  if (o.strikes < 1) throw std::invalid_argument("primitive option strikes must be >= 1");
  if (o.slices < 1) throw std::invalid_argument("primitive option slices must be >= 1");
}

void check_point(const Eigen::Vector3d& p, const char* what) {
  if (!p.allFinite()) throw std::invalid_argument(std::string("primitive: the ") + what + " is not finite");
}

// The TCP pose at orientation `rotation` that puts tcp_from_point at `point`.
Eigen::Isometry3d tcp_for_point(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& tcp_from_point,
                                const Eigen::Vector3d& point) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = point - rotation * tcp_from_point;
  return pose;
}

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

class Builder {
 public:
  Builder(std::string name, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& tcp_from_point)
      : rotation_(rotation) {
    primitive_.name = std::move(name);
    primitive_.tcp_from_point = tcp_from_point;
  }
  // The point (not the TCP) to `point`.
  Builder& to(const Eigen::Vector3d& point, const std::string& label, GripperEvent gripper = GripperEvent::none) {
    primitive_.waypoints.push_back({tcp_for_point(rotation_, primitive_.tcp_from_point, point), gripper, label});
    return *this;
  }
  Builder& contact(const Eigen::Vector3d& point, const std::string& label, GripperEvent gripper = GripperEvent::none) {
    to(point, label, gripper);
    primitive_.contacts.push_back({primitive_.waypoints.size() - 1, point});
    return *this;
  }
  // The grasp's own waypoints at the TCP position `at` (the tool is not held yet: the TCP, not the point, goes
  // there): above, descend, close, lift. With `contact`, the descent is the primitive's contact (pick's).
  Builder& grasp(const Eigen::Vector3d& at, const PrimitiveOptions& o, bool contact = false) {
    tcp_to(at + o.approach_height * kUp, "above grasp", GripperEvent::open);
    tcp_to(at, "descend to grasp");
    if (contact) primitive_.contacts.push_back({primitive_.waypoints.size() - 1, at});
    tcp_to(at, "close", GripperEvent::close);
    tcp_to(at + o.lift_height * kUp, "lift");
    return *this;
  }
  // The tool tasks' start: the grasp, or nothing when a plan's pick has put the tool in the hand already.
  Builder& take_tool(const Eigen::Vector3d& at, const PrimitiveOptions& o) {
    if (!o.tool_in_hand) return grasp(at, o);
    primitive_.gripper_at_start = GripperState::closed;
    return *this;
  }
  Primitive build() { return std::move(primitive_); }

 private:
  void tcp_to(const Eigen::Vector3d& tcp, const std::string& label, GripperEvent gripper = GripperEvent::none) {
    primitive_.waypoints.push_back({tcp_for_point(rotation_, Eigen::Vector3d::Zero(), tcp), gripper, label});
  }

  Eigen::Matrix3d rotation_;
  Primitive primitive_;
};

Eigen::Vector3d point_in_tcp(const Eigen::Isometry3d& base_from_tcp_grasp, const Eigen::Vector3d& point) {
  return base_from_tcp_grasp.inverse() * point;
}

Primitive place(const char* name, const Eigen::Isometry3d& carry, const Eigen::Vector3d& place_point,
                const Eigen::Vector3d& tcp_from_point, const PrimitiveOptions& o) {
  check_options(o);
  check_point(place_point, "place point");
  Builder b(name, carry.linear(), tcp_from_point);
  b.to(place_point + o.approach_height * kUp, "above place point")
      .contact(place_point, "descend to place point")
      .to(place_point, "release", GripperEvent::open)
      .to(place_point + o.approach_height * kUp, "retreat");
  Primitive p = b.build();
  p.gripper_at_start = GripperState::closed;
  return p;
}

}  // namespace

Eigen::Isometry3d half_turned(const Eigen::Isometry3d& base_from_tcp) {
  return base_from_tcp * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ());
}

Primitive pick(const Eigen::Isometry3d& base_from_tcp_grasp, const PrimitiveOptions& o) {
  check_options(o);
  check_point(base_from_tcp_grasp.translation(), "grasp");
  Builder b("pick", base_from_tcp_grasp.linear(), Eigen::Vector3d::Zero());
  b.grasp(base_from_tcp_grasp.translation(), o, true);
  return b.build();
}

Primitive place_in(const Eigen::Isometry3d& carry, const Eigen::Vector3d& place_point,
                   const Eigen::Vector3d& tcp_from_point, const PrimitiveOptions& o) {
  return place("place_in", carry, place_point, tcp_from_point, o);
}

Primitive place_on(const Eigen::Isometry3d& carry, const Eigen::Vector3d& place_point,
                   const Eigen::Vector3d& tcp_from_point, const PrimitiveOptions& o) {
  return place("place_on", carry, place_point, tcp_from_point, o);
}

Primitive pound(const Eigen::Isometry3d& grasp, const Eigen::Vector3d& pound_point, const Eigen::Vector3d& target,
                const PrimitiveOptions& o) {
  check_options(o);
  check_point(pound_point, "pound point");
  check_point(target, "target");
  Builder b("pound", grasp.linear(), point_in_tcp(grasp, pound_point));
  b.take_tool(grasp.translation(), o);
  const Eigen::Vector3d above = target + o.strike_height * kUp;
  b.to(above, "above target");
  for (int s = 1; s <= o.strikes; ++s)
    b.contact(target, "strike " + std::to_string(s)).to(above, "raise " + std::to_string(s));
  b.to(above + o.lift_height * kUp, "lift tool");
  return b.build();
}

Primitive cut(const Eigen::Isometry3d& grasp, const Eigen::Vector3d& edge_midpoint,
              const Eigen::Vector3d& edge_direction, const Eigen::Vector3d& target, const PrimitiveOptions& o) {
  check_options(o);
  check_point(edge_midpoint, "edge midpoint");
  check_point(target, "target");
  Eigen::Vector3d along(edge_direction.x(), edge_direction.y(), 0);
  if (!along.allFinite() || along.norm() < 1e-6)
    throw std::invalid_argument("cut: the edge direction has no horizontal part (a vertical or unknown edge)");
  along.normalize();
  Builder b("cut", grasp.linear(), point_in_tcp(grasp, edge_midpoint));
  b.take_tool(grasp.translation(), o);
  for (int s = 1; s <= o.slices; ++s) {
    const double sign = s % 2 == 1 ? 1.0 : -1.0;  // back and forth
    const Eigen::Vector3d start = target - sign * 0.5 * o.slice_length * along;
    const Eigen::Vector3d end = target + sign * 0.5 * o.slice_length * along;
    const std::string n = std::to_string(s);
    b.to(start + o.tool_clearance * kUp, "above slice " + n)
        .to(start, "down for slice " + n)
        .contact(target, "slice " + n + " through target")
        .to(end, "slice " + n + " end")
        .to(end + o.tool_clearance * kUp, "up after slice " + n);
  }
  b.to(target + (o.tool_clearance + o.lift_height) * kUp, "lift tool");
  return b.build();
}

Primitive scoop(const Eigen::Isometry3d& grasp, const Eigen::Vector3d& scoop_point, const Eigen::Vector3d& source,
                const Eigen::Vector3d& destination, const PrimitiveOptions& o) {
  check_options(o);
  check_point(scoop_point, "scoop point");
  check_point(source, "source");
  check_point(destination, "destination");
  // Drag away from the hand, along the tool as it is held (horizontal part of grasp -> scoop point).
  Eigen::Vector3d drag = scoop_point - grasp.translation();
  drag.z() = 0;
  drag = drag.norm() > 1e-6 ? drag.normalized() : Eigen::Vector3d::UnitX();
  Builder b("scoop", grasp.linear(), point_in_tcp(grasp, scoop_point));
  b.take_tool(grasp.translation(), o);
  const Eigen::Vector3d in = source - o.scoop_depth * kUp;
  const Eigen::Vector3d dragged = in + o.scoop_drag * drag;
  b.to(source + o.tool_clearance * kUp, "above source")
      .contact(in, "into source")
      .to(dragged, "drag")
      .to(dragged + (o.tool_clearance + o.scoop_depth) * kUp, "lift from source")
      .to(destination + o.tool_clearance * kUp, "above destination")
      .contact(destination, "down to destination")
      .to(destination + (o.tool_clearance + o.lift_height) * kUp, "lift tool");
  return b.build();
}

}  // namespace affctx::arm
