// vedem's compiled serial vector operations (serial_vector_ops.hpp) give SUNDIALS' own results:
// element-wise ones exactly, reductions to round-off of the sum.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "vedem/integrate/serial_vector_ops.hpp"
#include "vedem/integrate/sundials_handles.hpp"

namespace vs = vedem::sundials;  // (SUNDIALS has a global namespace sundials too)

namespace {

constexpr sunindextype kN = 1003;  // not a multiple of 4: the partial sums' tail is exercised

struct Vectors {
  vs::Context ctx;
  vs::Vector ref, mine;  // the same operation on a SUNDIALS vector and on a compiled one
  Vectors() : ref(kN, ctx), mine(kN, ctx) { vs::use_compiled_serial_ops(mine.get()); }
};

void fill(N_Vector v, unsigned seed, double lo = -2.0, double hi = 3.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(lo, hi);
  double* d = N_VGetArrayPointer(v);
  for (sunindextype i = 0; i < N_VGetLength(v); ++i) d[i] = U(rng);
}

bool same(N_Vector a, N_Vector b) {
  const double *x = N_VGetArrayPointer(a), *y = N_VGetArrayPointer(b);
  for (sunindextype i = 0; i < N_VGetLength(a); ++i)
    if (x[i] != y[i]) return false;
  return true;
}

}  // namespace

TEST_CASE("compiled serial vector operations equal SUNDIALS' element-wise operations exactly") {
  vs::Context ctx;
  vs::Vector x(kN, ctx), y(kN, ctx), zr(kN, ctx), zm(kN, ctx), xm(kN, ctx), ym(kN, ctx);
  vs::use_compiled_serial_ops(xm.get());
  vs::use_compiled_serial_ops(ym.get());
  vs::use_compiled_serial_ops(zm.get());
  fill(x.get(), 1);
  fill(y.get(), 2, 0.5, 4.0);  // no zero: Div and Inv are defined everywhere
  N_VScale_Serial(1.0, x.get(), xm.get());
  N_VScale_Serial(1.0, y.get(), ym.get());

  N_VLinearSum_Serial(0.3, x.get(), -1.7, y.get(), zr.get());
  N_VLinearSum(0.3, xm.get(), -1.7, ym.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));
  N_VProd_Serial(x.get(), y.get(), zr.get());
  N_VProd(xm.get(), ym.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));
  N_VDiv_Serial(x.get(), y.get(), zr.get());
  N_VDiv(xm.get(), ym.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));
  N_VAbs_Serial(x.get(), zr.get());
  N_VAbs(xm.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));
  N_VInv_Serial(y.get(), zr.get());
  N_VInv(ym.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));
  N_VAddConst_Serial(x.get(), 0.25, zr.get());
  N_VAddConst(xm.get(), 0.25, zm.get());
  CHECK(same(zr.get(), zm.get()));
  N_VCompare_Serial(1.0, x.get(), zr.get());
  N_VCompare(1.0, xm.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));
  CHECK(N_VMin(xm.get()) == N_VMin_Serial(x.get()));
  CHECK(N_VMaxNorm(xm.get()) == N_VMaxNorm_Serial(x.get()));
  CHECK(N_VMinQuotient(xm.get(), ym.get()) == N_VMinQuotient_Serial(x.get(), y.get()));

  // In place (z = x), as CVODE calls it.
  N_VScale_Serial(1.0, x.get(), zr.get());
  N_VScale_Serial(1.0, x.get(), zm.get());
  N_VLinearSum_Serial(1.0, zr.get(), 2.0, y.get(), zr.get());
  N_VLinearSum(1.0, zm.get(), 2.0, ym.get(), zm.get());
  CHECK(same(zr.get(), zm.get()));

  // InvTest with a zero: false, the zero entry left as it was.
  N_VConst_Serial(7.0, zr.get());
  N_VConst(7.0, zm.get());
  N_VGetArrayPointer(x.get())[5] = 0.0;
  N_VGetArrayPointer(xm.get())[5] = 0.0;
  CHECK(N_VInvTest_Serial(x.get(), zr.get()) == SUNFALSE);
  CHECK(N_VInvTest(xm.get(), zm.get()) == SUNFALSE);
  CHECK(same(zr.get(), zm.get()));

  // Constraint masks with every constraint kind (2, 1, 0, -1, -2) and values of both signs and 0.
  vs::Vector c(kN, ctx), cm(kN, ctx);
  vs::use_compiled_serial_ops(cm.get());
  for (sunindextype i = 0; i < kN; ++i) {
    const double kinds[5] = {2.0, 1.0, 0.0, -1.0, -2.0};
    N_VGetArrayPointer(c.get())[i] = N_VGetArrayPointer(cm.get())[i] = kinds[i % 5];
    const double v = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 1.0 : -1.0);
    N_VGetArrayPointer(x.get())[i] = N_VGetArrayPointer(xm.get())[i] = v;
  }
  CHECK(N_VConstrMask_Serial(c.get(), x.get(), zr.get()) ==
        N_VConstrMask(cm.get(), xm.get(), zm.get()));
  CHECK(same(zr.get(), zm.get()));
}

TEST_CASE("compiled serial reductions equal SUNDIALS' to round-off, and clones inherit them") {
  Vectors v;
  vs::Context& ctx = v.ctx;
  vs::Vector w(kN, ctx), wm(kN, ctx), id(kN, ctx), idm(kN, ctx);
  vs::use_compiled_serial_ops(wm.get());
  vs::use_compiled_serial_ops(idm.get());
  fill(v.ref.get(), 3);
  fill(w.get(), 4, 0.1, 10.0);
  fill(id.get(), 5, -1.0, 1.0);
  N_VScale_Serial(1.0, v.ref.get(), v.mine.get());
  N_VScale_Serial(1.0, w.get(), wm.get());
  N_VScale_Serial(1.0, id.get(), idm.get());
  // Reordered sums of kN positive (or mixed, for the dot product) terms: relative differences of a
  // few ulp times the number of terms at most (1003 x 1.1e-16 ~ 1e-13 bounds them loosely).
  const double tol = 1e-13;
  CHECK(N_VWrmsNorm(v.mine.get(), wm.get()) ==
        Approx(N_VWrmsNorm_Serial(v.ref.get(), w.get())).epsilon(tol));
  CHECK(N_VWrmsNormMask(v.mine.get(), wm.get(), idm.get()) ==
        Approx(N_VWrmsNormMask_Serial(v.ref.get(), w.get(), id.get())).epsilon(tol));
  CHECK(N_VWL2Norm(v.mine.get(), wm.get()) ==
        Approx(N_VWL2Norm_Serial(v.ref.get(), w.get())).epsilon(tol));
  CHECK(N_VL1Norm(v.mine.get()) == Approx(N_VL1Norm_Serial(v.ref.get())).epsilon(tol));
  const double dr = N_VDotProd_Serial(v.ref.get(), w.get());
  CHECK(std::abs(N_VDotProd(v.mine.get(), wm.get()) - dr) <=
        tol * N_VL1Norm_Serial(v.ref.get()) * N_VMaxNorm_Serial(w.get()));

  // A clone (as CVODE makes its work vectors) carries the compiled table.
  N_Vector clone = N_VClone(v.mine.get());
  REQUIRE(clone != nullptr);
  CHECK(clone->ops->nvwrmsnorm == v.mine.get()->ops->nvwrmsnorm);
  CHECK(clone->ops->nvwrmsnorm != v.ref.get()->ops->nvwrmsnorm);
  N_VDestroy(clone);
}

TEST_CASE(
    "compiled fused operations equal their definitions, also with the output among the inputs") {
  vs::Context ctx;
  std::vector<vs::Vector> X;
  for (int j = 0; j < 6; ++j) {
    X.emplace_back(kN, ctx);
    vs::use_compiled_serial_ops(X.back().get());
    fill(X.back().get(), 10 + j);
  }
  std::vector<N_Vector> V;
  for (auto& x : X) V.push_back(x.get());
  double c[6] = {0.5, -1.0, 2.0, 0.125, -3.0, 1.5};
  // Reference: z = sum_j c_j V_j term by term in the order j = 0, 1, ... (what the loop adds).
  std::vector<double> ref(kN, 0.0);
  for (sunindextype i = 0; i < kN; ++i) {
    double s = c[0] * N_VGetArrayPointer(V[0])[i];
    for (int j = 1; j < 6; ++j) s += c[j] * N_VGetArrayPointer(V[j])[i];
    ref[i] = s;
  }
  // Output aliasing the last input (CVODE writes z = V[0] or others in place).
  REQUIRE(N_VLinearCombination(6, c, V.data(), V[5]) == 0);
  bool equal = true;
  for (sunindextype i = 0; i < kN; ++i) equal = equal && N_VGetArrayPointer(V[5])[i] == ref[i];
  CHECK(equal);

  // Z_j = a_j x + Y_j in place (Z = Y).
  vs::Vector xs(kN, ctx);
  vs::use_compiled_serial_ops(xs.get());
  fill(xs.get(), 30);
  std::vector<std::vector<double>> before;
  for (int j = 0; j < 3; ++j)
    before.emplace_back(N_VGetArrayPointer(V[j]), N_VGetArrayPointer(V[j]) + kN);
  double a[3] = {1.0, -0.5, 4.0};
  REQUIRE(N_VScaleAddMulti(3, a, xs.get(), V.data(), V.data()) == 0);
  equal = true;
  for (int j = 0; j < 3; ++j)
    for (sunindextype i = 0; i < kN; ++i)
      equal = equal &&
              N_VGetArrayPointer(V[j])[i] == a[j] * N_VGetArrayPointer(xs.get())[i] + before[j][i];
  CHECK(equal);

  double nrm[2] = {0.0, 0.0};
  N_Vector W[2] = {V[0], V[1]};
  REQUIRE(N_VWrmsNormVectorArray(2, W, W, nrm) == 0);
  CHECK(nrm[0] == N_VWrmsNorm(V[0], V[0]));
  CHECK(nrm[1] == N_VWrmsNorm(V[1], V[1]));
}
