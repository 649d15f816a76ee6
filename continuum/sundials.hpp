// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// RAII owners of the SUNDIALS 6 objects the band solver uses.
// Every SUNDIALS call goes through check(), which throws NumericalError on a
// negative return flag; constructors throw when a create call returns NULL.
#include <cvode/cvode.h>
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <string>

namespace ws::continuum::sun {

/// Throws NumericalError naming the call and the flag when flag < 0; returns flag otherwise.
int check(int flag, const char* call);

/// SUNContext (one per solver; SUNDIALS 6 requires it for every object).
class Context {
 public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

/// Serial N_Vector of length n.
class Vector {
 public:
  Vector(sunindextype n, const Context& ctx);
  ~Vector();
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  N_Vector get() const { return v_; }
  double* data() const { return N_VGetArrayPointer_Serial(v_); }
  double& operator[](sunindextype i) const { return data()[i]; }

 private:
  N_Vector v_ = nullptr;
};

/// Dense n x n matrix with its dense direct linear solver.
class DenseLinearSolver {
 public:
  DenseLinearSolver(const Vector& tmpl, sunindextype n, const Context& ctx);
  ~DenseLinearSolver();
  DenseLinearSolver(const DenseLinearSolver&) = delete;
  DenseLinearSolver& operator=(const DenseLinearSolver&) = delete;
  SUNMatrix matrix() const { return A_; }
  SUNLinearSolver solver() const { return ls_; }

 private:
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
};

/// Integrator or solver memory (CVODE, KINSOL): frees it and installs an error
/// handler that stores the last message instead of printing it, so failed trial
/// shots stay quiet; last_message() reports it.
class SolverMemory {
 public:
  using Handler = void (*)(int, const char*, const char*, char*, void*);
  using Free = void (*)(void**);
  using SetHandler = int (*)(void*, Handler, void*);
  SolverMemory(void* mem, Free free, SetHandler set_handler, const char* create_call);
  ~SolverMemory();
  SolverMemory(const SolverMemory&) = delete;
  SolverMemory& operator=(const SolverMemory&) = delete;
  void* get() const { return mem_; }
  const std::string& last_message() const { return message_; }

 private:
  static void error_handler(int code, const char* module, const char* function, char* msg, void* data);
  void* mem_ = nullptr;
  Free free_ = nullptr;
  std::string message_;
};

/// CVODE memory (BDF).
class Cvode : public SolverMemory {
 public:
  explicit Cvode(const Context& ctx);
};

/// KINSOL memory.
class Kinsol : public SolverMemory {
 public:
  explicit Kinsol(const Context& ctx);
};

}  // namespace ws::continuum::sun
