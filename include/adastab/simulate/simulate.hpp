// adastab/simulate/simulate.hpp -- the simulation engine in one include
// (see docs/simulation.md). The loop, the plants' interface, LinearPlant, the
// recorder and the metrics are compiled in adastab::core; CvodeIntegrator and
// NonlinearPlant (SUNDIALS, private) in adastab::simulation, which this
// include therefore needs at link time:
//   plant.hpp            the Plant interface (advance over [t, t+h], outputs)
//   linear_plant.hpp     LTI plant, exact matrix-exponential steps and cost
//   nonlinear_plant.hpp  a user's f(t, x, u, z) integrated by CVODE
//   cvode_integrator.hpp RAII wrapper of SUNDIALS CVODE (BDF, Newton, dense)
//   loop.hpp             the sampled-data loop, events, sensors, status
//   recorder.hpp         time series at the sampling instants, CSV
//   metrics.hpp          exact cost integrals, the thesis' named metrics
//   function_controller.hpp  a callable law as an AdaptiveController
//   progress.hpp         progress on stderr when it is a terminal
#pragma once

#include "adastab/simulate/cvode_integrator.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/simulate/metrics.hpp"
#include "adastab/simulate/nonlinear_plant.hpp"
#include "adastab/simulate/plant.hpp"
#include "adastab/simulate/progress.hpp"
#include "adastab/simulate/recorder.hpp"
