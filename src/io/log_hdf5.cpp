// log.h5: one table, the dataset /log, of one compound row per logged cycle, one field per column of the
// schema, named as log.csv's columns: t in double precision (an hour at 1 kHz needs more than float's 7
// digits), the mode as an HDF5 enum of the controller's modes, the stick's flags as bytes, every other value
// in single precision (7 significant digits: 0.1 um at a metre, 1e-6 N at 15 N). Chunks of 8192 rows, byte-
// shuffled and deflated; the table grows by a whole chunk at a time (the rest when the log closes) and the
// file is flushed after each, so a run cut off leaves a readable file of every whole chunk before.
// Attributes: on /log, per column its signal, unit and description; on the file, the scenario as given (its
// YAML, the overrides) and as resolved (the world's MJCF).

#include "io/log_hdf5.hpp"

#include <hdf5.h>

#include <cstring>
#include <fstream>

#include "io/input_error.hpp"

namespace coopmanip::io {

namespace {

// Rows per HDF5 chunk: written whole (a chunk rewritten as it fills would leave its old copies' space in the
// file). 8192 rows of the reference cell (86 columns) deflate to 8 % of their CSV, 4096 to 11 %, 16384 to 6 %
// (60 s of two_puma_box.yaml, shuffled, deflate 4): 8192 keeps the pending bytes under 3 MB for it.
constexpr hsize_t kChunkRows = 8192;
constexpr unsigned kDeflateLevel = 4;

// One HDF5 identifier, closed with its own function when it goes.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack on stderr by default; coopmanip reports its own one-line errors instead.
void quietErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

enum class Kind { kDouble, kFloat, kMode, kFlag, kPhase };

// Named values as an HDF5 enum of bytes, each its index in `values` (the caller closes it).
template <class Value, std::size_t K>
hid_t enumType(const Value (&values)[K], std::string_view (*name)(Value)) {
  const hid_t type = H5Tenum_create(H5T_NATIVE_INT8);
  for (Value v : values) {
    const std::int8_t value = static_cast<std::int8_t>(v);
    H5Tenum_insert(type, std::string(name(v)).c_str(), &value);
  }
  return type;
}

// The controller's modes and a pick and place's phases.
hid_t modeType() { return enumType(control::kModes, &control::modeName); }
hid_t phaseType() { return enumType(control::kTaskPhases, &control::taskPhaseName); }

// Variable-length UTF-8 text, as every string attribute is written and read (HDF5 does not convert between
// character sets). The caller closes it.
hid_t utf8Text() {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  return type;
}

void stringAttribute(hid_t object, const char* name, const std::string& text) {
  Id type(utf8Text(), H5Tclose);
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id attribute(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* data = text.c_str();
  H5Awrite(attribute, type, &data);
}

void stringsAttribute(hid_t object, const char* name, const std::vector<std::string>& texts) {
  Id type(utf8Text(), H5Tclose);
  const hsize_t n = texts.size();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Id attribute(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  std::vector<const char*> data;
  for (const std::string& t : texts) data.push_back(t.c_str());
  H5Awrite(attribute, type, data.data());
}

void numberAttribute(hid_t object, const char* name, double value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id attribute(H5Acreate2(object, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attribute, H5T_NATIVE_DOUBLE, &value);
}

class Hdf5File : public LogFile {
 public:
  Hdf5File(const std::string& path, const SignalSchema& schema, const LogContext& context)
      : path_(path), width_(schema.width()) {
    quietErrors();
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file_ < 0) throw InputError(path, 0, "", "cannot create the log (HDF5)");
    try {
      describeColumns(schema);
      makeTable(schema);
      describeRun(context);
      H5Fflush(file_, H5F_SCOPE_LOCAL);
    } catch (...) {
      close();
      throw;
    }
  }
  ~Hdf5File() override {
    if (pending_ > 0) writeRows(pending_);
    close();
  }

  // Packs the rows; every whole chunk of them goes to the file.
  void write(const double* rows, std::size_t count) override {
    for (std::size_t r = 0; r < count; ++r) {
      pack(rows + r * width_, bytes_.data() + pending_ * row_size_);
      if (++pending_ == kChunkRows) writeRows(pending_);
    }
  }

 private:
  void writeRows(std::size_t count) {
    const hsize_t start = rows_, n = count;
    rows_ += count;
    pending_ = 0;
    const hsize_t extent = rows_;
    H5Dset_extent(table_, &extent);
    Id file_space(H5Dget_space(table_), H5Sclose);
    H5Sselect_hyperslab(file_space, H5S_SELECT_SET, &start, nullptr, &n, nullptr);
    Id memory_space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    H5Dwrite(table_, type_, memory_space, file_space, H5P_DEFAULT, bytes_.data());
    H5Fflush(file_, H5F_SCOPE_LOCAL);
  }

  void describeColumns(const SignalSchema& schema) {
    kinds_.assign(width_, Kind::kFloat);
    for (const Signal& s : schema.signals())
      for (std::size_t c = 0; c < s.columns.size(); ++c)
        kinds_[s.offset + c] = s.name == "time"                      ? Kind::kDouble
                               : s.format == Signal::Format::kMode ? Kind::kMode
                               : s.format == Signal::Format::kFlag ? Kind::kFlag
                               : s.format == Signal::Format::kPhase ? Kind::kPhase
                                                                   : Kind::kFloat;
  }

  // Per column, its signal's name, unit and description (the table's attributes).
  static void describeTable(hid_t table, const SignalSchema& schema) {
    std::vector<std::string> signals(schema.width()), units(schema.width()), descriptions(schema.width());
    for (const Signal& s : schema.signals())
      for (std::size_t c = 0; c < s.columns.size(); ++c) {
        signals[s.offset + c] = s.name;
        units[s.offset + c] = s.unit;
        descriptions[s.offset + c] = s.description;
      }
    stringsAttribute(table, "columns", schema.columns());
    stringsAttribute(table, "signals", signals);
    stringsAttribute(table, "units", units);
    stringsAttribute(table, "descriptions", descriptions);
  }

  void makeTable(const SignalSchema& schema) {
    offsets_.resize(width_);
    row_size_ = 0;
    for (std::size_t c = 0; c < width_; ++c) {
      offsets_[c] = row_size_;
      row_size_ += kinds_[c] == Kind::kDouble ? 8 : kinds_[c] == Kind::kFloat ? 4 : 1;
    }
    bytes_.resize(kChunkRows * row_size_);
    type_ = H5Tcreate(H5T_COMPOUND, row_size_);
    const Id mode(modeType(), H5Tclose), phase(phaseType(), H5Tclose);
    for (std::size_t c = 0; c < width_; ++c) {
      const hid_t field = kinds_[c] == Kind::kDouble ? H5T_IEEE_F64LE
                          : kinds_[c] == Kind::kFloat ? H5T_IEEE_F32LE
                          : kinds_[c] == Kind::kMode  ? static_cast<hid_t>(mode)
                          : kinds_[c] == Kind::kPhase ? static_cast<hid_t>(phase)
                                                      : H5T_STD_U8LE;
      H5Tinsert(type_, schema.columns()[c].c_str(), offsets_[c], field);
    }
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = kChunkRows;
    Id space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
    Id properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(properties, 1, &chunk);
    H5Pset_shuffle(properties);
    H5Pset_deflate(properties, kDeflateLevel);
    table_ = H5Dcreate2(file_, "log", type_, space, H5P_DEFAULT, properties, H5P_DEFAULT);
    if (table_ < 0) throw InputError(path_, 0, "", "cannot create the log's table (HDF5)");
    describeTable(table_, schema);
  }

  void describeRun(const LogContext& context) {
    stringAttribute(file_, "format", "coopmanip run log 1: /log, one row per logged control cycle");
    stringAttribute(file_, "scenario", context.scenario_name);
    stringAttribute(file_, "scenario_yaml", context.scenario_text);
    stringAttribute(file_, "overrides", context.overrides);
    stringAttribute(file_, "scene_mjcf", context.scene_xml);
    numberAttribute(file_, "control_rate_hz", context.control_rate);
  }

  void pack(const double* row, unsigned char* out) const {
    for (std::size_t c = 0; c < width_; ++c) {
      unsigned char* at = out + offsets_[c];
      switch (kinds_[c]) {
        case Kind::kDouble: std::memcpy(at, &row[c], 8); break;
        case Kind::kFloat: {
          const float v = static_cast<float>(row[c]);
          std::memcpy(at, &v, 4);
          break;
        }
        case Kind::kMode:
        case Kind::kPhase: *at = static_cast<unsigned char>(static_cast<std::int8_t>(row[c])); break;
        case Kind::kFlag: *at = row[c] != 0.0 ? 1 : 0; break;
      }
    }
  }

  void close() {
    if (table_ >= 0) H5Dclose(table_);
    if (type_ >= 0) H5Tclose(type_);
    if (file_ >= 0) H5Fclose(file_);
    table_ = type_ = file_ = -1;
  }

  std::string path_;
  std::size_t width_;
  hid_t file_ = -1, type_ = -1, table_ = -1;
  std::vector<Kind> kinds_;
  std::vector<std::size_t> offsets_;
  std::size_t row_size_ = 0;
  hsize_t rows_ = 0;                 // in the file
  std::size_t pending_ = 0;          // packed in bytes_, not yet written
  std::vector<unsigned char> bytes_;  // a chunk's rows, packed as the table's type
};

std::vector<std::string> readStrings(hid_t object, const char* name) {
  std::vector<std::string> out;
  if (H5Aexists(object, name) <= 0) return out;
  Id attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  Id space(H5Aget_space(attribute), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  Id type(utf8Text(), H5Tclose);
  std::vector<char*> data(static_cast<std::size_t>(std::max<hssize_t>(n, 0)), nullptr);
  if (n > 0 && H5Aread(attribute, type, data.data()) >= 0) {
    for (char* s : data) out.emplace_back(s ? s : "");
    H5Dvlen_reclaim(type, space, H5P_DEFAULT, data.data());
  }
  return out;
}

}  // namespace

std::unique_ptr<LogFile> openHdf5LogFile(const std::string& path, const SignalSchema& schema,
                                         const LogContext& context) {
  return std::make_unique<Hdf5File>(path, schema, context);
}

bool isHdf5File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char signature[8] = {};
  in.read(signature, 8);
  return in.gcount() == 8 && std::memcmp(signature, "\x89HDF\r\n\x1a\n", 8) == 0;
}

// Every field read as a double (the mode, an enum HDF5 does not convert to a number, as its byte).
LogTable readHdf5Log(const std::string& path) {
  quietErrors();
  Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError(path, 0, "", "cannot open the HDF5 log");
  if (H5Lexists(file, "log", H5P_DEFAULT) <= 0) throw InputError(path, 0, "log", "expected a table /log, got none");
  Id table(H5Dopen2(file, "log", H5P_DEFAULT), H5Dclose);
  Id file_type(H5Dget_type(table), H5Tclose);
  if (H5Tget_class(file_type) != H5T_COMPOUND) throw InputError(path, 0, "log", "expected a table of named columns");
  LogTable out;
  const int fields = H5Tget_nmembers(file_type);
  const std::size_t row = sizeof(double) * static_cast<std::size_t>(fields);
  Id numbers(H5Tcreate(H5T_COMPOUND, row), H5Tclose);
  std::vector<int> enums;
  for (int c = 0; c < fields; ++c) {
    char* name = H5Tget_member_name(file_type, static_cast<unsigned>(c));
    out.columns.emplace_back(name);
    H5free_memory(name);
    Id member(H5Tget_member_type(file_type, static_cast<unsigned>(c)), H5Tclose);
    if (H5Tget_class(member) == H5T_ENUM) enums.push_back(c);
    else H5Tinsert(numbers, out.columns.back().c_str(), sizeof(double) * static_cast<std::size_t>(c), H5T_NATIVE_DOUBLE);
  }
  out.units = readStrings(table, "units");
  out.units.resize(out.columns.size());
  Id space(H5Dget_space(table), H5Sclose);
  const std::size_t rows = static_cast<std::size_t>(std::max<hssize_t>(H5Sget_simple_extent_npoints(space), 0));
  out.values.assign(rows * out.columns.size(), 0.0);
  if (rows == 0) return out;
  if (H5Dread(table, numbers, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data()) < 0)
    throw InputError(path, 0, "log", "cannot read the table");
  for (int c : enums) {
    Id member(H5Tget_member_type(file_type, static_cast<unsigned>(c)), H5Tclose);
    Id as_byte(H5Tcreate(H5T_COMPOUND, 1), H5Tclose);
    H5Tinsert(as_byte, out.columns[c].c_str(), 0, member);
    std::vector<std::int8_t> values(rows);
    if (H5Dread(table, as_byte, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
      throw InputError(path, 0, out.columns[c], "cannot read the column");
    for (std::size_t r = 0; r < rows; ++r) out.values[r * fields + c] = values[r];
  }
  return out;
}

}  // namespace coopmanip::io
