"""Identification: linear regression (thesis 4.3.3); later gray-box and NLS fits."""
from rigtools.identification.regression import LinearRegression, linear_regression
from rigtools.identification.nls import CurveFit, NLSResult, fit_curve, gauss_newton, levenberg_marquardt, numerical_jacobian

__all__ = ["LinearRegression", "linear_regression",
           "CurveFit", "NLSResult", "fit_curve", "gauss_newton", "levenberg_marquardt", "numerical_jacobian"]
from rigtools.identification.graybox import (GrayBoxFit, GrayBoxModel, IdentificationError, continuous_kalman_gain, fit_graybox,
                      sampled_kalman_gain, sampled_noise_covariance)

__all__ += ["GrayBoxFit", "GrayBoxModel", "IdentificationError", "fit_graybox", "sampled_noise_covariance",
            "sampled_kalman_gain", "continuous_kalman_gain"]
