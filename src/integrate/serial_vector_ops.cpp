// Compiled loops for the operations of a SUNDIALS serial vector (serial_vector_ops.hpp).
#include "vedem/integrate/serial_vector_ops.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "vedem/core/error.hpp"

namespace vedem::sundials {

namespace {

using Index = sunindextype;

inline realtype* data(N_Vector v) { return NV_DATA_S(v); }
inline Index length(N_Vector v) { return NV_LENGTH_S(v); }

// Four interleaved partial sums of term(i), i = 0..n-1, added in a fixed order.
template <class Term>
realtype sum4(Index n, Term term) {
  realtype s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  Index i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += term(i);
    s1 += term(i + 1);
    s2 += term(i + 2);
    s3 += term(i + 3);
  }
  for (; i < n; ++i) s0 += term(i);
  return (s0 + s1) + (s2 + s3);
}

// Element-wise loops: each z[i] is written after every operand of index i is read, so z may be
// any of the operands (as SUNDIALS allows).
void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const realtype *xd = data(x), *yd = data(y);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void constant(realtype c, N_Vector z) {
  realtype* zd = data(z);
  std::fill(zd, zd + length(z), c);
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = data(x), *yd = data(y);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = data(x), *yd = data(y);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = data(x);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const realtype* xd = data(x);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const realtype* xd = data(x);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, realtype b, N_Vector z) {
  const realtype* xd = data(x);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

realtype dot(N_Vector x, N_Vector y) {
  const realtype *xd = data(x), *yd = data(y);
  return sum4(length(x), [=](Index i) { return xd[i] * yd[i]; });
}

realtype max_norm(N_Vector x) {
  const realtype* xd = data(x);
  const Index n = length(x);
  realtype m = 0.0;
  for (Index i = 0; i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}

realtype weighted_square_sum(N_Vector x, N_Vector w) {
  const realtype *xd = data(x), *wd = data(w);
  return sum4(length(x), [=](Index i) {
    const realtype p = xd[i] * wd[i];
    return p * p;
  });
}

realtype weighted_square_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const realtype *xd = data(x), *wd = data(w), *md = data(id);
  return sum4(length(x), [=](Index i) {
    const realtype p = md[i] > 0.0 ? xd[i] * wd[i] : 0.0;
    return p * p;
  });
}

// sqrt(sum (x_i w_i)^2 / n)
realtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<realtype>(length(x)));
}

// The same over the entries with id_i > 0, still divided by the full length n.
realtype wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_mask(x, w, id) / static_cast<realtype>(length(x)));
}

realtype minimum(N_Vector x) {
  const realtype* xd = data(x);
  const Index n = length(x);
  if (n < 1) return DBL_MAX;
  realtype m = xd[0];
  for (Index i = 1; i < n; ++i) m = std::min(m, xd[i]);
  return m;
}

realtype wl2_norm(N_Vector x, N_Vector w) { return std::sqrt(weighted_square_sum(x, w)); }

realtype l1_norm(N_Vector x) {
  const realtype* xd = data(x);
  return sum4(length(x), [=](Index i) { return std::abs(xd[i]); });
}

// z_i = 1 where |x_i| >= c, else 0.
void compare(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = data(x);
  realtype* zd = data(z);
  const Index n = length(x);
  for (Index i = 0; i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}

// z_i = 1 / x_i where x_i != 0 (z_i untouched where x_i == 0); true when no x_i is zero.
booleantype inv_test(N_Vector x, N_Vector z) {
  const realtype* xd = data(x);
  realtype* zd = data(z);
  const Index n = length(x);
  booleantype none_zero = SUNTRUE;
  for (Index i = 0; i < n; ++i) {
    if (xd[i] == 0.0)
      none_zero = SUNFALSE;
    else
      zd[i] = 1.0 / xd[i];
  }
  return none_zero;
}

// Constraint c_i: 2 means x_i > 0, 1 means x_i >= 0, -1 means x_i <= 0, -2 means x_i < 0, 0 none.
// m_i = 1 where x_i violates its constraint, else 0; true when none is violated.
booleantype constr_mask(N_Vector c, N_Vector x, N_Vector m) {
  const realtype *cd = data(c), *xd = data(x);
  realtype* md = data(m);
  const Index n = length(x);
  booleantype all_met = SUNTRUE;
  for (Index i = 0; i < n; ++i) {
    md[i] = 0.0;
    if (cd[i] == 0.0) continue;
    const bool violated = (std::abs(cd[i]) > 1.5 && xd[i] * cd[i] <= 0.0) ||
                          (std::abs(cd[i]) > 0.5 && xd[i] * cd[i] < 0.0);
    if (violated) {
      md[i] = 1.0;
      all_met = SUNFALSE;
    }
  }
  return all_met;
}

// min over denom_i != 0 of num_i / denom_i; DBL_MAX (SUNDIALS' BIG_REAL) when every denom_i is 0.
realtype min_quotient(N_Vector num, N_Vector denom) {
  const realtype *nd = data(num), *dd = data(denom);
  const Index n = length(num);
  realtype m = DBL_MAX;
  for (Index i = 0; i < n; ++i)
    if (dd[i] != 0.0) m = std::min(m, nd[i] / dd[i]);
  return m;
}

// z = sum_j c_j V_j (z may be one of the V_j).
int linear_combination(int nvec, realtype* c, N_Vector* V, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], V[0], z);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], V[0], c[1], V[1], z);
    return 0;
  }
  // One pass: every V_j[i] is read before z[i] is written, so z may be any V_j; the terms are
  // added in the order j = 0, 1, ...
  std::vector<const realtype*> v(static_cast<std::size_t>(nvec));
  for (int j = 0; j < nvec; ++j) v[static_cast<std::size_t>(j)] = data(V[j]);
  realtype* zd = data(z);
  const Index n = length(z);
  for (Index i = 0; i < n; ++i) {
    realtype s = c[0] * v[0][i];
    for (int j = 1; j < nvec; ++j) s += c[j] * v[static_cast<std::size_t>(j)][i];
    zd[i] = s;
  }
  return 0;
}

// Z_j = a_j x + Y_j, j = 0..nvec-1 (Z_j may be Y_j).
int scale_add_multi(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) linear_sum(a[j], x, 1.0, Y[j], Z[j]);
  return 0;
}

int dot_multi(int nvec, N_Vector x, N_Vector* Y, realtype* d) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) d[j] = dot(x, Y[j]);
  return 0;
}

int linear_sum_array(int nvec, realtype a, N_Vector* X, realtype b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) linear_sum(a, X[j], b, Y[j], Z[j]);
  return 0;
}

int scale_array(int nvec, realtype* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) scale(c[j], X[j], Z[j]);
  return 0;
}

int const_array(int nvec, realtype c, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) constant(c, Z[j]);
  return 0;
}

int wrms_norm_array(int nvec, N_Vector* X, N_Vector* W, realtype* nrm) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) nrm[j] = wrms_norm(X[j], W[j]);
  return 0;
}

int wrms_norm_mask_array(int nvec, N_Vector* X, N_Vector* W, N_Vector id, realtype* nrm) {
  if (nvec < 1) return -1;
  for (int j = 0; j < nvec; ++j) nrm[j] = wrms_norm_mask(X[j], W[j], id);
  return 0;
}

int dot_multi_local(int nvec, N_Vector x, N_Vector* Y, realtype* d) {
  return dot_multi(nvec, x, Y, d);
}

}  // namespace

void use_compiled_serial_ops(N_Vector v) {
  if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL)
    throw Error("use_compiled_serial_ops: the vector is not a SUNDIALS serial vector");
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = &linear_sum;
  o->nvconst = &constant;
  o->nvprod = &prod;
  o->nvdiv = &div;
  o->nvscale = &scale;
  o->nvabs = &absolute;
  o->nvinv = &inverse;
  o->nvaddconst = &add_const;
  o->nvdotprod = &dot;
  o->nvmaxnorm = &max_norm;
  o->nvwrmsnorm = &wrms_norm;
  o->nvwrmsnormmask = &wrms_norm_mask;
  o->nvmin = &minimum;
  o->nvwl2norm = &wl2_norm;
  o->nvl1norm = &l1_norm;
  o->nvcompare = &compare;
  o->nvinvtest = &inv_test;
  o->nvconstrmask = &constr_mask;
  o->nvminquotient = &min_quotient;
  o->nvlinearcombination = &linear_combination;
  o->nvscaleaddmulti = &scale_add_multi;
  o->nvdotprodmulti = &dot_multi;
  o->nvlinearsumvectorarray = &linear_sum_array;
  o->nvscalevectorarray = &scale_array;
  o->nvconstvectorarray = &const_array;
  o->nvwrmsnormvectorarray = &wrms_norm_array;
  o->nvwrmsnormmaskvectorarray = &wrms_norm_mask_array;
  // Local reductions: a serial vector is its own whole.
  o->nvdotprodlocal = &dot;
  o->nvmaxnormlocal = &max_norm;
  o->nvminlocal = &minimum;
  o->nvl1normlocal = &l1_norm;
  o->nvinvtestlocal = &inv_test;
  o->nvconstrmasklocal = &constr_mask;
  o->nvminquotientlocal = &min_quotient;
  o->nvwsqrsumlocal = &weighted_square_sum;
  o->nvwsqrsummasklocal = &weighted_square_sum_mask;
  o->nvdotprodmultilocal = &dot_multi_local;
}

}  // namespace vedem::sundials
