"""Identification: regression, nonlinear least squares, gray-box fits, the one multistart search,
and the rigs’ fits built on them (friction, hammer test, mount, servo, stroke, components).
"""
from rigtools.identification.regression import LinearRegression, linear_regression
from rigtools.identification.nls import CurveFit, NLSResult, fit_curve, gauss_newton, levenberg_marquardt, numerical_jacobian

__all__ = ["LinearRegression", "linear_regression",
           "CurveFit", "NLSResult", "fit_curve", "gauss_newton", "levenberg_marquardt", "numerical_jacobian"]
from rigtools.identification.graybox import (GrayBoxFit, GrayBoxModel, IdentificationError, continuous_kalman_gain, fit_graybox,
                      sampled_kalman_gain, sampled_noise_covariance)

__all__ += ["GrayBoxFit", "GrayBoxModel", "IdentificationError", "fit_graybox", "sampled_noise_covariance",
            "sampled_kalman_gain", "continuous_kalman_gain"]
from rigtools.identification import components, friction, graybox, hammer, mount, nls, regression, \
    search, servo, stroke  # noqa: F401  (the subpackage's modules, as attributes)
