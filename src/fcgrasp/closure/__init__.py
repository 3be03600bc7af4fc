"""Force closure: the errors of eq. (5)-(6), the quality, their Jacobians and the control laws."""

from .errors import (appendix_jacobians, contact_errors, error_jacobian, friction_half_angle,
                     is_force_closure, lyapunov_gradient, quality, signed_errors)
from .laws import LAWS, GradientLaw, LevenbergMarquardt, TanhLaw, get_law

__all__ = ["appendix_jacobians", "contact_errors", "error_jacobian", "friction_half_angle",
           "is_force_closure", "lyapunov_gradient", "quality", "signed_errors", "LAWS",
           "GradientLaw", "LevenbergMarquardt", "TanhLaw", "get_law"]
