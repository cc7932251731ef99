"""Symbolic actions: schemas for both domains, grounding, and the action model of a scene."""

from tamp.actions.grounding import Operator
from tamp.actions.library import BY_NAME, HAND, SCHEMAS
from tamp.actions.model import ActionModel, model_for
from tamp.actions.schema import Schema

__all__ = ["ActionModel", "BY_NAME", "HAND", "Operator", "SCHEMAS", "Schema", "model_for"]
