#pragma once
/// The adaptive model integrators rk45 and dop853 (internal header): the model's (x, v, W) packed
/// into one vector y = [x (3n), v (3n), W] and advanced by ode::EmbeddedStepper.
/// Pinned particles have zero derivatives, so their entries stay bit-identical and are left out
/// of the error norm. The plane friction cap uses the trial step; the barrier is applied by
/// advance() after the accepted step. The stepper's step-size memory persists across calls; the
/// FSAL derivative is reused only while the workspace cache is valid and the state is unchanged.
#include <string>

#include "hooke/integrator.hpp"
#include "hooke/ode.hpp"

namespace hooke::detail {

class AdaptiveModelIntegrator : public Integrator {
public:
    /// Options read from the scene's integrator block: rtol, atol, h0, min_step, max_step,
    /// safety, beta. Throws std::invalid_argument naming an unknown or invalid option.
    AdaptiveModelIntegrator(ode::Method method, const IntegratorSpec& spec, std::string name,
                            std::string label, double default_tol);
    std::string_view name() const override { return name_; }
    std::string_view label() const override { return label_; }
    int evals_per_step() const override { return 0; }
    bool adaptive() const override { return true; }
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override;
    const ode::Options& options() const { return stepper_.options(); }

private:
    void rhs(const double* y, double* dydt) const;

    std::string name_, label_;
    ode::EmbeddedStepper stepper_;
    std::vector<double> y_;
    const Model* model_ = nullptr;
    std::size_t n3_ = 0, n_free_ = 0;
    double t_end_ = 0;
};

}  // namespace hooke::detail
