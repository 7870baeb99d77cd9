// The physics plant in a build without MuJoCo (NTRAILER_WITH_MUJOCO off or libmujoco-dev
// absent): every run of plant.model: mujoco is refused with plant_refusal's one line.
#include <ntrailer/core/error.hpp>
#include <ntrailer/plant/plant.hpp>

namespace ntrailer {

bool mujoco_available() noexcept {
  return false;
}

struct MujocoPlant::Impl {
  PhysicsState state;
};

MujocoPlant::MujocoPlant(const Vehicle<double>&, const PlantParams& plant, const std::string&,
                         const StateVector<double, kDynamic>&) {
  PlantParams p = plant;
  p.model = PlantModel::mujoco;
  throw Error(ErrorKind::invalid_input, *plant_refusal(p, false));
}

MujocoPlant::~MujocoPlant() = default;
MujocoPlant::MujocoPlant(MujocoPlant&&) noexcept = default;
MujocoPlant& MujocoPlant::operator=(MujocoPlant&&) noexcept = default;

void MujocoPlant::advance(StateVector<double, kDynamic>&, const Velocity<double>&,
                          double) noexcept {}

const PhysicsState& MujocoPlant::state() const noexcept {
  return impl_->state;
}

PhysicsModelInfo MujocoPlant::info() const {
  return {};
}

}  // namespace ntrailer
