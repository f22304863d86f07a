"""Parameter identification: staged fits on lmfit (plans, fitter, results)."""

from tyrefit.fit.fitter import fit
from tyrefit.fit.plan import FitPlan, Selector, Stage, default_plan
from tyrefit.fit.problem import predict_steady
from tyrefit.fit.result import FitResult, StageResult
from tyrefit.fit.session import fit_files

__all__ = ["FitPlan", "FitResult", "Selector", "Stage", "StageResult", "default_plan", "fit",
           "fit_files", "predict_steady"]
