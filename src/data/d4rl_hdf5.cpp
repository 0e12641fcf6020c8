#include "data/d4rl_hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"

namespace boms::data {

namespace {

// Owns an HDF5 identifier.
struct H {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~H() {
    if (id >= 0 && close) close(id);
  }
  H(const H&) = delete;
  operator hid_t() const { return id; }
};

void quiet_hdf5() {
  static bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

hid_t bool_type() {  // h5py's layout of numpy bool: an int8 enum FALSE=0, TRUE=1
  hid_t t = H5Tenum_create(H5T_NATIVE_INT8);
  signed char f = 0, tr = 1;
  H5Tenum_insert(t, "FALSE", &f);
  H5Tenum_insert(t, "TRUE", &tr);
  return t;
}

void write_array(hid_t file, const std::string& name, hid_t memtype, const void* data, std::int64_t rows,
                 int cols, const std::string& path) {
  int rank = cols > 0 ? 2 : 1;
  hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols > 0 ? cols : 1)};
  H space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  H plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (rows > 0) {
    hsize_t chunk[2] = {std::min<hsize_t>(dims[0], 65536), dims[1]};
    H5Pset_chunk(plist, rank, chunk);
    H5Pset_deflate(plist, 4);
  }
  H lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t filetype = memtype == H5T_NATIVE_FLOAT ? H5T_IEEE_F32LE : memtype;
  H ds(H5Dcreate2(file, name.c_str(), filetype, space, lcpl, plist, H5P_DEFAULT), H5Dclose);
  if (ds < 0 || (rows > 0 && H5Dwrite(ds, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
    throw IoError(path + ": " + name, "a writable HDF5 dataset", "an HDF5 write error");
}

struct Shape {
  int rank = 0;
  hsize_t dims[4] = {0, 0, 0, 0};
};

Shape shape_of(hid_t ds) {
  H sp(H5Dget_space(ds), H5Sclose);
  Shape s;
  s.rank = H5Sget_simple_extent_ndims(sp);
  if (s.rank > 4) s.rank = 4;
  H5Sget_simple_extent_dims(sp, s.dims, nullptr);
  return s;
}

std::string shape_str(const Shape& s) {
  std::string r = "[";
  for (int i = 0; i < s.rank; ++i) r += (i ? ", " : "") + std::to_string(s.dims[i]);
  return r + "]";
}

bool exists(hid_t file, const std::string& name) {
  // Check each path component so that a missing group is not an error.
  std::string part;
  for (std::size_t i = 0; i <= name.size(); ++i) {
    if (i == name.size() || name[i] == '/') {
      if (H5Lexists(file, name.substr(0, i).c_str(), H5P_DEFAULT) <= 0) return false;
    }
  }
  return true;
}

// Reads a float matrix [N, cols] (cols = 0: a vector [N] or [N, 1]).
std::vector<float> read_floats(hid_t file, const std::string& name, const std::string& path,
                               std::int64_t* rows, int* cols, bool vector) {
  if (!exists(file, name)) throw InputError(path, "a dataset '" + name + "' (D4RL layout)", "it missing");
  H ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  H type(H5Dget_type(ds), H5Tclose);
  H5T_class_t cls = H5Tget_class(type);
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    throw InputError(path + ": " + name, "a numeric (float) dataset", "a non-numeric HDF5 type");
  Shape s = shape_of(ds);
  if (vector) {
    if (!(s.rank == 1 || (s.rank == 2 && s.dims[1] == 1)))
      throw InputError(path + ": " + name, "shape [N] or [N, 1]", "shape " + shape_str(s));
    *cols = 1;
  } else {
    if (s.rank != 2) throw InputError(path + ": " + name, "shape [N, dim]", "shape " + shape_str(s));
    *cols = static_cast<int>(s.dims[1]);
  }
  *rows = static_cast<std::int64_t>(s.dims[0]);
  std::vector<float> v(static_cast<std::size_t>(*rows) * *cols);
  if (!v.empty() && H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw InputError(path + ": " + name, "readable float data",
                     "an HDF5 read error (truncated or corrupted file?)");
  return v;
}

std::vector<std::uint8_t> read_flags(hid_t file, const std::string& name, const std::string& path,
                                     std::int64_t* rows) {
  if (!exists(file, name)) throw InputError(path, "a dataset '" + name + "' (D4RL layout)", "it missing");
  H ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  Shape s = shape_of(ds);
  if (!(s.rank == 1 || (s.rank == 2 && s.dims[1] == 1)))
    throw InputError(path + ": " + name, "shape [N] or [N, 1]", "shape " + shape_str(s));
  *rows = static_cast<std::int64_t>(s.dims[0]);
  std::vector<std::uint8_t> out(*rows);
  if (out.empty()) return out;
  H type(H5Dget_type(ds), H5Tclose);
  H5T_class_t cls = H5Tget_class(type);
  herr_t st = -1;
  if (cls == H5T_ENUM) {
    H native(H5Tget_native_type(type, H5T_DIR_ASCEND), H5Tclose);
    if (H5Tget_size(native) != 1) throw InputError(path + ": " + name, "a 1-byte bool enum", "a wider enum");
    std::vector<signed char> raw(*rows);
    st = H5Dread(ds, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    for (std::int64_t i = 0; i < *rows; ++i) out[i] = raw[i] != 0;
  } else if (cls == H5T_INTEGER) {
    std::vector<long long> raw(*rows);
    st = H5Dread(ds, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    for (std::int64_t i = 0; st >= 0 && i < *rows; ++i) {
      if (raw[i] != 0 && raw[i] != 1)
        throw InputError(path + ": " + name + " row " + std::to_string(i), "0 or 1", std::to_string(raw[i]));
      out[i] = raw[i] != 0;
    }
  } else if (cls == H5T_FLOAT) {
    std::vector<double> raw(*rows);
    st = H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    for (std::int64_t i = 0; i < *rows; ++i) {
      if (!(raw[i] == 0.0 || raw[i] == 1.0))
        throw InputError(path + ": " + name + " row " + std::to_string(i), "0 or 1", std::to_string(raw[i]));
      out[i] = raw[i] != 0;
    }
  } else {
    throw InputError(path + ": " + name, "bool, integer or float flags", "another HDF5 type");
  }
  if (st < 0)
    throw InputError(path + ": " + name, "readable data",
                     "an HDF5 read error (truncated or corrupted file?)");
  return out;
}

herr_t collect_attr(hid_t loc, const char* name, const H5A_info_t*, void* op) {
  auto* meta = static_cast<std::map<std::string, std::string>*>(op);
  H a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  H t(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(t) != H5T_STRING) return 0;
  if (H5Tis_variable_str(t) > 0) {
    char* s = nullptr;
    H mt(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mt, H5T_VARIABLE);
    H5Tset_cset(mt, H5Tget_cset(t));
    if (H5Aread(a, mt, &s) >= 0 && s) {
      (*meta)[name] = s;
      H5free_memory(s);
    }
  } else {
    std::size_t n = H5Tget_size(t);
    std::string s(n, '\0');
    if (H5Aread(a, t, s.data()) >= 0) (*meta)[name] = std::string(s.c_str());
  }
  return 0;
}

// Scalar metadata stored as datasets (as real D4RL files do: metadata/algorithm,
// metadata/policy/...), read into "a/b" keys; arrays (policy weights) are skipped.
struct MetaWalk {
  std::map<std::string, std::string>* meta;
  std::string prefix;
};

herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t*, void* op) {
  auto* w = static_cast<MetaWalk*>(op);
  const std::string key = w->prefix + name;
  H5O_info_t info;
  if (H5Oget_info_by_name(group, name, &info, H5P_DEFAULT) < 0) return 0;
  if (info.type == H5O_TYPE_GROUP) {
    H sub(H5Gopen2(group, name, H5P_DEFAULT), H5Gclose);
    if (sub < 0) return 0;
    MetaWalk inner{w->meta, key + "/"};
    hsize_t idx = 0;
    H5Literate(sub, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, collect_dataset, &inner);
    return 0;
  }
  if (info.type != H5O_TYPE_DATASET) return 0;
  H ds(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
  if (ds < 0) return 0;
  H space(H5Dget_space(ds), H5Sclose);
  if (space < 0 || H5Sget_simple_extent_npoints(space) != 1) return 0;  // scalars only
  H t(H5Dget_type(ds), H5Tclose);
  const auto cls = H5Tget_class(t);
  if (cls == H5T_STRING) {
    if (H5Tis_variable_str(t) > 0) {
      char* s = nullptr;
      H mt(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mt, H5T_VARIABLE);
      H5Tset_cset(mt, H5Tget_cset(t));  // h5py writes UTF-8
      if (H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &s) >= 0 && s) {
        (*w->meta)[key] = s;
        H5free_memory(s);
      }
    } else {
      std::string s(H5Tget_size(t), '\0');
      if (H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()) >= 0)
        (*w->meta)[key] = std::string(s.c_str());
    }
  } else if (cls == H5T_INTEGER || cls == H5T_FLOAT) {
    double v = 0;
    if (H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) >= 0) {
      char b[64];
      std::snprintf(b, sizeof b, "%.17g", v);
      (*w->meta)[key] = b;
    }
  }
  return 0;
}

}  // namespace

void write_d4rl(const std::string& path, const Dataset& d) {
  quiet_hdf5();
  d.validate(path);
  std::string tmp = path + ".tmp";
  {
    H file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (file < 0) throw IoError(path, "a writable location for an HDF5 file", "H5Fcreate failed");
    const std::int64_t n = d.size();
    write_array(file, "observations", H5T_NATIVE_FLOAT, d.observations.data(), n, d.obs_dim, path);
    write_array(file, "actions", H5T_NATIVE_FLOAT, d.actions.data(), n, d.act_dim, path);
    write_array(file, "next_observations", H5T_NATIVE_FLOAT, d.next_observations.data(), n, d.obs_dim, path);
    write_array(file, "rewards", H5T_NATIVE_FLOAT, d.rewards.data(), n, 0, path);
    H bt(bool_type(), H5Tclose);
    write_array(file, "terminals", bt, d.terminals.data(), n, 0, path);
    write_array(file, "timeouts", bt, d.timeouts.data(), n, 0, path);
    if (d.has_infos()) {
      write_array(file, "infos/qpos", H5T_NATIVE_FLOAT, d.qpos.data(), n, d.nq, path);
      write_array(file, "infos/qvel", H5T_NATIVE_FLOAT, d.qvel.data(), n, d.nv, path);
    }
    if (d.has_mocap())
      write_array(file, "infos/mocap", H5T_NATIVE_FLOAT, d.mocap.data(), n, 7 * d.nmocap, path);
    H g(H5Gcreate2(file, "metadata", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    for (const auto& [k, v] : d.metadata) {
      H st(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(st, v.size() + 1);
      H sp(H5Screate(H5S_SCALAR), H5Sclose);
      H a(H5Acreate2(g, k.c_str(), st, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      H5Awrite(a, st, v.c_str());
    }
  }
  core::commit_file(tmp, path);
}

namespace {

template <class T>
void keep_rows(std::vector<T>& v, std::size_t width, const std::vector<char>& keep) {
  if (v.empty() || width == 0) return;
  std::size_t out = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) std::copy(v.begin() + i * width, v.begin() + (i + 1) * width, v.begin() + (out++) * width);
  v.resize(out * width);
}

}  // namespace

void derive_next_observations(Dataset& d, const std::string& path) {
  const std::size_t n = d.terminals.size(), od = static_cast<std::size_t>(d.obs_dim);
  std::vector<char> keep(n, 0);
  for (std::size_t i = 0; i + 1 < n; ++i) keep[i] = !d.terminals[i] && !d.timeouts[i];
  std::vector<float> next;
  next.reserve(n * od);
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i])
      next.insert(next.end(), d.observations.begin() + (i + 1) * od, d.observations.begin() + (i + 2) * od);
  const std::size_t kept = std::count(keep.begin(), keep.end(), 1);
  keep_rows(d.observations, od, keep);
  keep_rows(d.actions, static_cast<std::size_t>(d.act_dim), keep);
  keep_rows(d.rewards, 1, keep);
  keep_rows(d.terminals, 1, keep);
  keep_rows(d.timeouts, 1, keep);
  keep_rows(d.qpos, static_cast<std::size_t>(d.nq), keep);
  keep_rows(d.qvel, static_cast<std::size_t>(d.nv), keep);
  keep_rows(d.mocap, static_cast<std::size_t>(7 * d.nmocap), keep);
  d.next_observations = std::move(next);
  spdlog::warn(
      "{}: no 'next_observations': each row's next observation is the next row's within its episode (as "
      "D4RL's qlearning_dataset derives them); the {} rows that end an episode (terminal, timeout, or the "
      "file's last row) are dropped, since the file does not hold their next observation",
      path, n - kept);
}

Dataset read_d4rl(const std::string& path) {
  quiet_hdf5();
  if (!std::filesystem::exists(path)) throw IoError(path, "a D4RL HDF5 file", "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "an HDF5 file", "not HDF5 (or truncated)");
  H file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file < 0) throw InputError(path, "a readable HDF5 file", "H5Fopen failed (corrupted?)");
  Dataset d;
  std::int64_t n = 0, rows = 0;
  int cols = 0;
  // observations give the row count (D4RL's main array); every other array is checked against it.
  d.observations = read_floats(file, "observations", path, &n, &d.obs_dim, false);
  auto rows_check = [&](const std::string& key, std::int64_t r) {
    if (r != n)
      throw InputError(path + ": " + key, std::to_string(n) + " rows (as many as observations)",
                       std::to_string(r) + " rows");
  };
  d.rewards = read_floats(file, "rewards", path, &rows, &cols, true);
  rows_check("rewards", rows);
  d.actions = read_floats(file, "actions", path, &rows, &d.act_dim, false);
  rows_check("actions", rows);
  const bool has_next = exists(file, "next_observations");
  if (has_next) {
    int ncols = 0;
    d.next_observations = read_floats(file, "next_observations", path, &rows, &ncols, false);
    rows_check("next_observations", rows);
    if (ncols != d.obs_dim)
      throw InputError(path + ": next_observations", std::to_string(d.obs_dim) + " columns (as observations)",
                       std::to_string(ncols));
  } else if (!exists(file, "timeouts")) {
    throw InputError(
        path, "'next_observations', or 'timeouts' to derive them from the next rows (D4RL v0/v1 files)",
        "neither");
  }
  d.terminals = read_flags(file, "terminals", path, &rows);
  rows_check("terminals", rows);
  if (exists(file, "timeouts")) {
    d.timeouts = read_flags(file, "timeouts", path, &rows);
    rows_check("timeouts", rows);
  } else {
    d.timeouts.assign(n, 0);
  }
  if (exists(file, "infos/qpos") && exists(file, "infos/qvel")) {
    d.qpos = read_floats(file, "infos/qpos", path, &rows, &d.nq, false);
    rows_check("infos/qpos", rows);
    d.qvel = read_floats(file, "infos/qvel", path, &rows, &d.nv, false);
    rows_check("infos/qvel", rows);
  }
  if (exists(file, "infos/mocap")) {
    int width = 0;
    d.mocap = read_floats(file, "infos/mocap", path, &rows, &width, false);
    rows_check("infos/mocap", rows);
    if (width % 7 != 0)
      throw InputError(path + ":infos/mocap", "7 values (pos, quat) per mocap body",
                       std::to_string(width) + " columns");
    d.nmocap = width / 7;
  }
  if (exists(file, "metadata")) {
    H g(H5Gopen2(file, "metadata", H5P_DEFAULT), H5Gclose);
    if (g >= 0) {
      hsize_t idx = 0;
      H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, collect_attr, &d.metadata);
      MetaWalk walk{&d.metadata, ""};
      hsize_t lidx = 0;
      H5Literate(g, H5_INDEX_NAME, H5_ITER_NATIVE, &lidx, collect_dataset,
                 &walk);  // real D4RL files: datasets
    }
  }
  if (!has_next) derive_next_observations(d, path);
  d.validate(path);
  return d;
}

void check_dims(const Dataset& d, int obs_dim, int act_dim, const std::string& where,
                const std::string& task) {
  if (d.obs_dim != obs_dim || d.act_dim != act_dim)
    throw InputError(where,
                     "observations of width " + std::to_string(obs_dim) + " and actions of width " +
                         std::to_string(act_dim) + " (task " + task + ")",
                     "widths " + std::to_string(d.obs_dim) + " and " + std::to_string(d.act_dim));
}

}  // namespace boms::data
