# Closed-form integrands (kdar/analytic.h) and the convergence measurement
# (kdar/convergence.h): the tests' and bench/'s exact truth.
target_sources(kdar_host PRIVATE
  analytic/analytic_integrand.cpp
  analytic/catalogue.cpp
  analytic/convergence.cpp
)
