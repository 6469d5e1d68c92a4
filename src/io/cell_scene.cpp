#include "io/cell_scene.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "coopmanip/model/robot_model.hpp"
#include "io/input_error.hpp"

namespace coopmanip::io {

namespace fs = std::filesystem;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

namespace {

// The shortest text that reads back as the same double (so the composed model has exactly the cell's
// numbers).
std::string fmt(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

std::string fmt(const Eigen::Vector3d& v) { return fmt(v.x()) + " " + fmt(v.y()) + " " + fmt(v.z()); }
std::string fmt(const Eigen::Quaterniond& q) {
  return fmt(q.w()) + " " + fmt(q.x()) + " " + fmt(q.y()) + " " + fmt(q.z());
}

// Attributes that name an element, or refer to one by name: all of them get the arm's prefix.
constexpr const char* kNameAttributes[] = {
    "name",     "class", "childclass", "body",   "body1",         "body2",  "joint",      "joint1",
    "joint2",   "site",  "geom",       "geom1",  "geom2",         "tendon", "actuator",   "objname",
    "material", "mesh",  "texture",    "hfield", "jointinparent", "target", "slidersite", "cranksite"};

void prefixNames(XMLElement* e, const std::string& prefix) {
  for (const char* attr : kNameAttributes)
    if (const char* value = e->Attribute(attr)) e->SetAttribute(attr, (prefix + "_" + value).c_str());
  for (XMLElement* child = e->FirstChildElement(); child; child = child->NextSiblingElement())
    prefixNames(child, prefix);
}

// What one arm file brings, parsed once.
struct ArmFile {
  XMLDocument doc;
  XMLElement* root = nullptr;
  std::string angle = "degree", eulerseq = "xyz", autolimits = "false";  // MuJoCo 2.2.2's defaults
  fs::path dir, meshdir, texturedir;
};

[[noreturn]] void armFail(const sim::CellArm& arm, const std::string& problem) {
  throw InputError(arm.model_file, 0, "arms." + arm.name + ".model", problem);
}

void readArm(const sim::CellArm& arm, ArmFile& file) {
  if (file.doc.LoadFile(arm.model_file.c_str()) != tinyxml2::XML_SUCCESS)
    armFail(arm, file.doc.ErrorID() == tinyxml2::XML_ERROR_FILE_NOT_FOUND ||
                         file.doc.ErrorID() == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED
                     ? "cannot read the file"
                     : std::string("not valid XML: ") + file.doc.ErrorStr());
  file.root = file.doc.FirstChildElement("mujoco");
  if (!file.root) armFail(arm, "expected an MJCF file (a <mujoco> element)");
  if (!file.root->FirstChildElement("worldbody"))
    armFail(arm, "expected a <worldbody> with the arm's bodies");
  if (file.root->FirstChildElement("include"))
    armFail(arm, "an arm file may not <include> others (merge them into it)");
  file.dir = fs::absolute(fs::path(arm.model_file)).parent_path();
  fs::path assetdir = file.dir;
  file.meshdir = file.texturedir = file.dir;
  if (const XMLElement* c = file.root->FirstChildElement("compiler")) {
    if (const char* v = c->Attribute("angle")) file.angle = v;
    if (const char* v = c->Attribute("eulerseq")) file.eulerseq = v;
    if (const char* v = c->Attribute("autolimits")) file.autolimits = v;
    if (const char* v = c->Attribute("assetdir")) file.meshdir = file.texturedir = file.dir / v;
    if (const char* v = c->Attribute("meshdir")) file.meshdir = file.dir / v;
    if (const char* v = c->Attribute("texturedir")) file.texturedir = file.dir / v;
  }
}

// A new child element with these attributes, in order.
XMLElement* element(XMLNode* parent, const char* name,
                    std::initializer_list<std::pair<const char*, std::string>> attributes = {}) {
  XMLElement* e = parent->GetDocument()->NewElement(name);
  for (const auto& [attribute, value] : attributes) e->SetAttribute(attribute, value.c_str());
  parent->InsertEndChild(e);
  return e;
}

// Friction and, for the weld grasp, no collisions, on every colliding geom of an arm's subtree.
void setCollisions(XMLElement* e, const SceneOptions& options) {
  if (std::string(e->Name()) == "geom") {
    const bool collides = e->IntAttribute("contype", 1) != 0 || e->IntAttribute("conaffinity", 1) != 0;
    if (collides && options.grasp == sim::GraspType::kWeld) {
      e->SetAttribute("contype", 0);
      e->SetAttribute("conaffinity", 0);
    } else if (collides && options.friction) {
      std::string rest = " 0.005 0.0001";  // MuJoCo's torsional and rolling defaults
      if (const char* f = e->Attribute("friction")) {
        const std::string given(f);
        const auto space = given.find(' ');
        rest = space == std::string::npos ? rest : given.substr(space);
      }
      e->SetAttribute("friction", (fmt(*options.friction) + rest).c_str());
    }
  }
  for (XMLElement* child = e->FirstChildElement(); child; child = child->NextSiblingElement())
    setCollisions(child, options);
}

// Builds the world's MJCF section by section (one function each): the arms' files read, the header and
// options, the arms' defaults and assets, the floor, light and cameras, the mounted arms, the object, and the
// arms' own sections with one weld per arm.
struct SceneComposer {
  const sim::Cell& cell;
  const SceneOptions& options;
  std::vector<std::unique_ptr<ArmFile>> files;
  std::vector<bool> has_defaults;
  XMLDocument doc;
  XMLElement* mujoco = nullptr;
  XMLElement* world = nullptr;

  void readArms() {
    for (const sim::CellArm& arm : cell.arms) {
      files.push_back(std::make_unique<ArmFile>());
      readArm(arm, *files.back());
      const ArmFile& first = *files.front();
      const ArmFile& f = *files.back();
      if (f.angle != first.angle || f.eulerseq != first.eulerseq || f.autolimits != first.autolimits)
        armFail(arm, "its <compiler> (angle " + f.angle + ", eulerseq " + f.eulerseq + ", autolimits " +
                         f.autolimits + ") differs from arm '" + cell.arms.front().name + "' (" + first.angle +
                         ", " + first.eulerseq + ", " + first.autolimits + "): one world has one compiler");
    }
  }

  void header(const std::string& name) {
    doc.InsertEndChild(doc.NewComment(
        (" The world of the cell '" + name +
         "', composed by coopmanip from its scenario: each arm's model mounted "
         "at its base, names prefixed with the arm's name. Standalone: MuJoCo's own tools open it. ")
            .c_str()));
    mujoco = element(&doc, "mujoco", {{"model", name}});
    element(mujoco, "compiler",
            {{"angle", files.empty() ? "radian" : files.front()->angle},
             {"eulerseq", files.empty() ? "XYZ" : files.front()->eulerseq},
             {"autolimits", files.empty() ? "true" : files.front()->autolimits}});
    // The friction grasp holds only with the Newton solver, elliptic cones and impratio 10 (docs/models.md).
    element(mujoco, "option",
            {{"timestep", options.timestep ? fmt(*options.timestep) : std::string("0.001")},
             {"gravity", "0 0 -9.8"},
             {"solver", "Newton"},
             {"cone", "elliptic"},
             {"impratio", options.impratio ? fmt(*options.impratio) : std::string("10")},
             {"iterations", "50"}});
    // MuJoCo 2.2.2 allocates njmax-square dense matrices and, by default, a stack sized for a dual solver's
    // njmax x njmax work, and mj_makeData clears them all: at the 300 rows per arm this had, 0.3 s and 249 MB
    // for eight Pandas, of which a run uses 248 rows and 0.26 MB. A cell's steps take at most 39 rows per arm
    // (the three-Panda pick and place; 31 for eight Pandas, 18 for two PUMAs): 120 per arm and 120 for the
    // object's supports leave three times that, and a step that still runs out of rows latches the safety
    // monitor (MuJoCo's warning). The Newton solver's stack is about nefc (nv + 64) + nv^2 mjtNums (33 000 at
    // eight Pandas' 248 rows, nv 78); this is that at njmax rows and the most joints a cell may have, four times.
    const int n = std::max(static_cast<int>(cell.arms.size()), 2);
    const long njmax = 120L * (n + 1);
    const long nv = 6L + static_cast<long>(model::kMaxArmDof) * n;
    const long nstack = 4 * (njmax * (nv + 64) + nv * nv) + 10000;
    element(mujoco, "size",
            {{"njmax", std::to_string(njmax)},
             {"nconmax", std::to_string(60 * n)},
             {"nstack", std::to_string(nstack)}});
    XMLElement* visual = element(mujoco, "visual");
    element(visual, "global", {{"offwidth", "1280"}, {"offheight", "720"}});
    element(visual, "quality", {{"shadowsize", "2048"}});
  }

  void defaults() {
    // Each arm's default classes, as class "<arm>" (its top-level defaults) and "<arm>_<class>" under it.
    XMLElement* defaults = nullptr;
    has_defaults.assign(cell.arms.size(), false);
    for (std::size_t i = 0; i < cell.arms.size(); ++i) {
      const XMLElement* d = files[i]->root->FirstChildElement("default");
      if (!d) continue;
      if (!defaults) defaults = element(mujoco, "default");
      XMLElement* copy = d->DeepClone(&doc)->ToElement();
      prefixNames(copy, cell.arms[i].name);
      copy->SetAttribute("class", cell.arms[i].name.c_str());
      defaults->InsertEndChild(copy);
      has_defaults[i] = true;
    }
  }

  void assets() {
    XMLElement* asset = element(mujoco, "asset");
    element(asset, "texture",
            {{"name", "grid"},
             {"type", "2d"},
             {"builtin", "checker"},
             {"rgb1", "0.82 0.82 0.84"},
             {"rgb2", "0.72 0.72 0.75"},
             {"width", "300"},
             {"height", "300"}});
    element(asset, "material",
            {{"name", "floor"}, {"texture", "grid"}, {"texrepeat", "6 6"}, {"reflectance", "0.05"}});
    for (std::size_t i = 0; i < cell.arms.size(); ++i) {
      const XMLElement* a = files[i]->root->FirstChildElement("asset");
      if (!a) continue;
      for (const XMLElement* c = a->FirstChildElement(); c; c = c->NextSiblingElement()) {
        XMLElement* copy = c->DeepClone(&doc)->ToElement();
        prefixNames(copy, cell.arms[i].name);
        const fs::path& dir = std::string(c->Name()) == "mesh" ? files[i]->meshdir : files[i]->texturedir;
        for (const char* attr :
             {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"})
          if (const char* value = copy->Attribute(attr))
            copy->SetAttribute(attr, fs::absolute(dir / value).lexically_normal().string().c_str());
        asset->InsertEndChild(copy);
      }
    }
  }

  void floorAndCameras() {
    // Where the cell is: around the object, out to the farthest base. The floor is centred on the world origin.
    const Eigen::Vector3d& p_WO = cell.object.p_WO;
    double reach = 0.0, extent = p_WO.head<2>().cwiseAbs().maxCoeff();
    for (const sim::CellArm& arm : cell.arms) {
      reach = std::max(reach, (arm.p_WB - p_WO).head<2>().norm());
      extent = std::max(extent, arm.p_WB.head<2>().cwiseAbs().maxCoeff());
    }
    for (const sim::CellSupport& support : cell.environment)  // the floor under every support
      extent = std::max(extent, support.p_W.head<2>().cwiseAbs().maxCoeff() + support.size.head<2>().norm() / 2.0);
    const double half_floor = std::max(1.5, extent + 0.9);
    const double back = std::max(1.5, 1.6 * reach);  // camera distance
    const Eigen::Vector3d look = p_WO + Eigen::Vector3d(0.0, 0.0, 0.1);

    world = element(mujoco, "worldbody");
    element(world, "light",
            {{"name", "sun"},
             {"pos", "0.5 0 3"},
             {"dir", "-0.2 0 -1"},
             {"directional", "true"},
             {"diffuse", "0.7 0.7 0.7"}});
    element(world, "geom",
            {{"name", "ground"},
             {"type", "box"},
             {"size", (fmt(half_floor) + " " + fmt(half_floor) + " 0.05")},
             {"pos", "0 0 0"},
             {"material", "floor"}});
    // Placeholders where the framed views (sim/cameras.hpp) are not given: the world frames them on the cell at
    // its initial pose when it is built.
    if (!options.cameras.empty()) {
      for (const sim::CameraView& view : options.cameras)
        element(world, "camera",
                {{"name", view.name}, {"pos", fmt(view.pos)}, {"quat", fmt(view.quat)}, {"fovy", fmt(view.fovy)}});
      return;
    }
    element(
        world, "camera",
        {{"name", "front"}, {"pos", fmt(look + Eigen::Vector3d(back, 0.0, 0.0))}, {"xyaxes", "0 1 0 0 0 1"}});
    element(world, "camera",
            {{"name", "three_quarter"},
             {"pos", fmt(look + Eigen::Vector3d(0.7 * back, 0.7 * back, 0.8 * back))},
             {"xyaxes", "-1 1 0 -0.8 -0.8 1.4"}});
    element(world, "camera",
            {{"name", "top"},
             {"pos", fmt(look + Eigen::Vector3d(back, 0.0, 1.5))},
             {"xyaxes", "0 1 0 -1.5 0 " + fmt(back)}});  // looking down at the object
  }

  void mountArms() {
    for (std::size_t i = 0; i < cell.arms.size(); ++i) {
      const sim::CellArm& arm = cell.arms[i];
      XMLElement* mount = element(world, "body", {{"name", arm.name}, {"pos", fmt(arm.p_WB)}});
      if (!arm.q_WB.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0))
        mount->SetAttribute("quat", fmt(arm.q_WB).c_str());
      if (has_defaults[i]) mount->SetAttribute("childclass", arm.name.c_str());
      const XMLElement* wb = files[i]->root->FirstChildElement("worldbody");
      for (const XMLElement* c = wb->FirstChildElement(); c; c = c->NextSiblingElement()) {
        XMLElement* copy = c->DeepClone(&doc)->ToElement();
        prefixNames(copy, arm.name);
        setCollisions(copy, options);
        mount->InsertEndChild(copy);
      }
    }
  }

  void object() {
    const sim::CellObject& o = cell.object;
    // The body's frame sits at the whole object's COM (the main shape's centre when it has no parts).
    const sim::ObjectMassProperties props = sim::objectMassProperties(o);
    const Eigen::Vector3d p_WC = o.parts.empty() ? o.p_WO : Eigen::Vector3d(o.p_WO + o.q_WO * props.com);
    XMLElement* object = element(world, "body", {{"name", "object"}, {"pos", fmt(p_WC)}});
    if (!o.q_WO.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0))
      object->SetAttribute("quat", fmt(o.q_WO).c_str());
    element(object, "freejoint", {{"name", "object"}});
    const Eigen::Matrix3d& I = props.I_C;
    if (o.parts.empty() || I.isDiagonal(0.0))
      element(object, "inertial",
              {{"pos", "0 0 0"}, {"mass", fmt(o.mass)}, {"diaginertia", fmt(Eigen::Vector3d(I.diagonal()))}});
    else
      element(object, "inertial",
              {{"pos", "0 0 0"},
               {"mass", fmt(o.mass)},
               {"fullinertia", fmt(Eigen::Vector3d(I.diagonal())) + " " + fmt(I(0, 1)) + " " + fmt(I(0, 2)) +
                                   " " + fmt(I(1, 2))}});
    const auto stiff = [&](XMLElement* g) {  // the main shape's contact: stiff (the friction grasp needs it)
      g->SetAttribute("solref", "0.008 1");
      g->SetAttribute("solimp", "0.99 0.999 0.001");
      g->SetAttribute("friction",
                      ((options.friction ? fmt(*options.friction) : "0.5") + " 0.005 0.0001").c_str());
      g->SetAttribute("condim", "3");
      g->SetAttribute("rgba", "0.85 0.55 0.2 1");
    };
    for (std::size_t k = 0; k < o.parts.size(); ++k) {
      XMLElement* part = element(object, "geom",
                                 {{"name", "object_part" + std::to_string(k + 1)},
                                  {"type", "box"},
                                  {"pos", fmt(Eigen::Vector3d(o.parts[k].position - props.com))},
                                  {"size", fmt(Eigen::Vector3d(o.parts[k].size / 2.0))}});
      stiff(part);
    }
    XMLElement* geom = element(object, "geom", {{"name", "object"}});
    if (!o.parts.empty()) geom->SetAttribute("pos", fmt(Eigen::Vector3d(-props.com)).c_str());
    if (o.shape == sim::ObjectShape::kBox) {
      geom->SetAttribute("type", "box");
      geom->SetAttribute("size", fmt(Eigen::Vector3d(o.size / 2.0)).c_str());
    } else {
      geom->SetAttribute("type", "cylinder");
      geom->SetAttribute("size", (fmt(o.size.x() / 2.0) + " " + fmt(o.size.z() / 2.0)).c_str());
    }
    stiff(geom);  // stiff contacts: the friction grasp needs them (docs/models.md)
    if (!cell.environment.empty())  // the object meets the arms (bit 1) and the supports (bit 2)
      for (XMLElement* g = object->FirstChildElement("geom"); g; g = g->NextSiblingElement("geom")) {
        g->SetAttribute("contype", 3);
        g->SetAttribute("conaffinity", 3);
      }
  }

  // The supports: fixed boxes of the world body, on collision bit 2, which only the object shares (and the
  // arms, bit 1, for a support that collides with them).
  void environment() {
    for (const sim::CellSupport& support : cell.environment) {
      const double mu = std::isfinite(support.friction) ? support.friction : options.friction.value_or(0.5);
      XMLElement* g = element(world, "geom",
                              {{"name", support.name},
                               {"type", "box"},
                               {"pos", fmt(support.p_W)},
                               {"size", fmt(Eigen::Vector3d(support.size / 2.0))},
                               {"friction", fmt(mu) + " 0.005 0.0001"},
                               {"condim", "3"},
                               {"solref", "0.03 1"},
                               {"solimp", "0.9 0.95 0.001"},
                               {"rgba", "0.55 0.5 0.45 1"}});
      if (!support.q_W.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0))
        g->SetAttribute("quat", fmt(support.q_W).c_str());
      g->SetAttribute("contype", support.collides_with_arms ? 3 : 2);
      g->SetAttribute("conaffinity", support.collides_with_arms ? 3 : 2);
    }
  }

  void armSections() {
    const std::vector<WeldPose>* welds = options.welds.empty() ? nullptr : &options.welds;
    // The arms' own contact, tendon and equality sections, then one weld per arm.
    const auto merge = [&](const char* section, bool classed) {
      XMLElement* out = nullptr;
      for (std::size_t i = 0; i < cell.arms.size(); ++i) {
        const XMLElement* s = files[i]->root->FirstChildElement(section);
        if (!s) continue;
        if (!out) out = element(mujoco, section);
        for (const XMLElement* c = s->FirstChildElement(); c; c = c->NextSiblingElement()) {
          XMLElement* copy = c->DeepClone(&doc)->ToElement();
          prefixNames(copy, cell.arms[i].name);
          if (classed && has_defaults[i] && !copy->Attribute("class"))
            copy->SetAttribute("class", cell.arms[i].name.c_str());
          out->InsertEndChild(copy);
        }
      }
      return out;
    };
    merge("contact", false);
    merge("tendon", true);
    XMLElement* equality = merge("equality", true);
    if (!equality) equality = element(mujoco, "equality");
    for (std::size_t i = 0; i < cell.arms.size(); ++i) {
      const sim::CellArm& arm = cell.arms[i];
      XMLElement* weld = element(equality, "weld",
                                 {{"name", (arm.name + "_grasp")},
                                  {"body1", (arm.name + "_" + arm.names.end_effector_body)},
                                  {"body2", "object"},
                                  {"active", options.grasp == sim::GraspType::kWeld ? "true" : "false"}});
      if (welds && i < welds->size())
        weld->SetAttribute("relpose", (fmt((*welds)[i].p_EO) + " " + fmt((*welds)[i].q_EO)).c_str());
      weld->SetAttribute("solref", "0.002 1");
      weld->SetAttribute("solimp", "0.9999 0.9999 0.001");
    }
    merge("actuator", true);
    merge("sensor", false);
    if (!options.initial_qpos.empty()) {  // MuJoCo's viewer opens at qpos0: the cell's own pose is this key
      std::string qpos;
      for (double v : options.initial_qpos) qpos += (qpos.empty() ? "" : " ") + fmt(v);
      element(element(mujoco, "keyframe"), "key", {{"name", "initial"}, {"qpos", qpos}});
    }
  }
};

}  // namespace

std::string composeScene(const sim::Cell& cell, const std::string& name, const SceneOptions& options) {
  SceneComposer c{cell, options};
  c.readArms();
  c.header(name);
  c.defaults();
  c.assets();
  c.floorAndCameras();
  c.mountArms();
  c.object();
  c.environment();
  c.armSections();
  tinyxml2::XMLPrinter printer;
  c.doc.Print(&printer);
  return printer.CStr();
}

}  // namespace coopmanip::io
