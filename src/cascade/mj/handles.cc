#include "cascade/mj/handles.h"

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

namespace cascade::mj {
namespace {

// mjVFS is ~2 MB (fixed arrays), so it lives on the heap.
struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

std::string FirstLine(const char* text) {
  std::string s(text);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return s;
}

}  // namespace

LoadResult LoadXmlString(const std::string& xml, const std::string& name) {
  if (xml.empty()) return {nullptr, name + ": the model file is empty (expected MJCF XML)"};
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* kVirtualName = "cascade_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kVirtualName, static_cast<int>(xml.size())) != 0) {
    return {nullptr, name + ": cannot allocate the virtual file for MuJoCo"};
  }
  const int index = mj_findFileVFS(vfs.get(), kVirtualName);
  // MuJoCo resolves meshes, textures and includes against the folder of the file it is
  // given: naming the virtual file as if it sat next to the model makes them resolve as
  // they would for the model itself (the virtual file system ignores the folder).
  const std::string folder = std::filesystem::path(name).parent_path().string();
  const std::string load_name = folder.empty() ? std::string(kVirtualName) : folder + "/" + kVirtualName;
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  std::array<char, 1024> error{};
  // One compile at a time: MuJoCo 2.2.2's XML loader keeps process-wide state (the last
  // parsed model, kept for mj_saveLastXML), and evaluation sweeps compile a world per run
  // on several threads. Compiling is a small part of any run, so nothing is lost.
  static std::mutex compile_mutex;
  const std::lock_guard<std::mutex> lock(compile_mutex);
  ModelPtr model(mj_loadXML(load_name.c_str(), vfs.get(), error.data(), static_cast<int>(error.size())));
  if (!model) return {nullptr, name + ": " + FirstLine(error.data())};
  if (error[0] != '\0') return {nullptr, name + ": MuJoCo warning: " + FirstLine(error.data())};
  return {std::move(model), ""};
}

LoadResult LoadXmlFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return {nullptr, path + ": is a directory, not a model file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return {nullptr, path + ": cannot open model file"};
  std::ostringstream text;
  text << in.rdbuf();
  return LoadXmlString(text.str(), path);
}

DataPtr MakeData(const mjModel* model) { return DataPtr(mj_makeData(model)); }

int Id(const mjModel* model, mjtObj type, const std::string& name) {
  return mj_name2id(model, type, name.c_str());
}

void CopyState(const mjModel* model, const mjData* src, mjData* dst) {
  dst->time = src->time;
  std::memcpy(dst->qpos, src->qpos, sizeof(mjtNum) * model->nq);
  std::memcpy(dst->qvel, src->qvel, sizeof(mjtNum) * model->nv);
  if (model->na > 0) std::memcpy(dst->act, src->act, sizeof(mjtNum) * model->na);
  if (model->nu > 0) std::memcpy(dst->ctrl, src->ctrl, sizeof(mjtNum) * model->nu);
  std::memcpy(dst->qacc_warmstart, src->qacc_warmstart, sizeof(mjtNum) * model->nv);
  std::memcpy(dst->qfrc_applied, src->qfrc_applied, sizeof(mjtNum) * model->nv);
  std::memcpy(dst->xfrc_applied, src->xfrc_applied, sizeof(mjtNum) * 6 * model->nbody);
}

int WarningCount(const mjData* data) {
  int total = 0;
  for (int i = 0; i < mjNWARNING; ++i) total += data->warning[i].number;
  return total;
}

}  // namespace cascade::mj
