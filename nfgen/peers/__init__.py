"""Independent peers of the generated code: CasADi (algorithmic differentiation, codegen)."""
