// RAII ownership for MuJoCo objects, and loading that reports every problem as text.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

namespace cascade::mj {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

/// Owning handle to a compiled model (const once loaded; shared by all threads).
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
/// Owning handle to simulation state (one per thread; never shared between rollouts).
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

/// Result of compiling MJCF: a model, or an empty pointer and a one-line message.
struct LoadResult {
  ModelPtr model;
  std::string error;  ///< Non-empty when loading failed, or when MuJoCo warned.
};

/// Compiles MJCF text held in memory. `name` is used in messages (usually the file path).
/// Any compiler warning is treated as an error: models of this project load clean.
LoadResult LoadXmlString(const std::string& xml, const std::string& name);

/// Reads and compiles an MJCF file.
LoadResult LoadXmlFile(const std::string& path);

/// Allocates data for `model`.
DataPtr MakeData(const mjModel* model);

/// Looks up an object id by name; returns -1 when absent.
int Id(const mjModel* model, mjtObj type, const std::string& name);

/// Copies the time and full physical state (qpos, qvel, act, ctrl, warm start) of `src`.
void CopyState(const mjModel* model, const mjData* src, mjData* dst);

/// Total warnings MuJoCo counted in `data` (instability, bad contact, ...), or 0.
int WarningCount(const mjData* data);

}  // namespace cascade::mj
