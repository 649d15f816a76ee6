// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/sundials.hpp"

#include <fmt/format.h>

#include "common/error.hpp"

namespace ws::continuum::sun {

int check(int flag, const char* call) {
  if (flag < 0) throw NumericalError(fmt::format("SUNDIALS: {} failed with flag {}", call, flag));
  return flag;
}

namespace {
template <class T>
T created(T p, const char* call) {
  if (p == nullptr) throw NumericalError(fmt::format("SUNDIALS: {} returned NULL", call));
  return p;
}
}  // namespace

Context::Context() { check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create"); }
Context::~Context() {
  if (ctx_ != nullptr) SUNContext_Free(&ctx_);
}

Vector::Vector(sunindextype n, const Context& ctx) : v_(created(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial")) {}
Vector::~Vector() {
  if (v_ != nullptr) N_VDestroy(v_);
}

DenseLinearSolver::DenseLinearSolver(const Vector& tmpl, sunindextype n, const Context& ctx)
    : A_(created(SUNDenseMatrix(n, n, ctx.get()), "SUNDenseMatrix")) {
  ls_ = SUNLinSol_Dense(tmpl.get(), A_, ctx.get());
  if (ls_ == nullptr) {
    SUNMatDestroy(A_);
    throw NumericalError("SUNDIALS: SUNLinSol_Dense returned NULL");
  }
}
DenseLinearSolver::~DenseLinearSolver() {
  if (ls_ != nullptr) SUNLinSolFree(ls_);
  if (A_ != nullptr) SUNMatDestroy(A_);
}

SolverMemory::SolverMemory(void* mem, Free free, SetHandler set_handler, const char* create_call)
    : mem_(created(mem, create_call)), free_(free) {
  check(set_handler(mem_, &SolverMemory::error_handler, this), "Set error handler");
}
SolverMemory::~SolverMemory() {
  if (mem_ != nullptr) free_(&mem_);
}
void SolverMemory::error_handler(int code, const char* module, const char* function, char* msg, void* data) {
  static_cast<SolverMemory*>(data)->message_ = fmt::format("{} {} (flag {}): {}", module, function, code, msg);
}

Cvode::Cvode(const Context& ctx)
    : SolverMemory(CVodeCreate(CV_BDF, ctx.get()), &CVodeFree, &CVodeSetErrHandlerFn, "CVodeCreate") {}

Kinsol::Kinsol(const Context& ctx) : SolverMemory(KINCreate(ctx.get()), &KINFree, &KINSetErrHandlerFn, "KINCreate") {}

}  // namespace ws::continuum::sun
