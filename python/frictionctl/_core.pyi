"""
Compiled core of frictionctl (friction models, plants, controllers, integrators).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Cascade', 'ChainedPlant', 'Coulomb', 'CoulombMass', 'Dahl', 'Differentiator', 'ElastoPlastic', 'Gms', 'InductionMotor', 'IntegrationError', 'LuGre', 'Maglev', 'MaxwellSlip', 'NullController', 'Pendulum', 'Pid', 'Sensor', 'SolverError', 'StickSlip', 'Stribeck', 'SuperTwisting', 'Switcher', 'Twisting', 'integrate', 'metrics', 'sundials_version']
class Stribeck:
    """
    Static Stribeck friction, eq. (3):
    
        F(v) = [Fc + (Fs - Fc) exp(-(|v|/vs)^ds)] sign(v) + Fv v
    
    Parameters
    ----------
    Fc : float, default 1.0 [N]
        Coulomb (kinetic) friction level; allowed [0, inf).
    Fs : float, default 1.5 [N]
        breakaway (static) friction level, >= Fc; allowed [0, inf).
    vs : float, default 0.001 [m/s]
        Stribeck velocity; allowed (0, inf).
    ds : float, default 2.0
        Stribeck shape exponent; allowed (0, inf).
    Fv : float, default 0.4 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    name: typing.ClassVar[str] = 'stribeck'
    nz: typing.ClassVar[int] = 0
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def force(self, v: typing.Any, q: typing.Any = 0.0, f_applied: typing.Any = 0.0) -> typing.Any:
        """
        Friction force; all arguments broadcast against each other.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        q : float or array_like, default 0
            Position [m] (used by position-dependent models).
        f_applied : float or array_like, default 0
            Sum of the non-friction forces on the body [N]; models with stiction balance it at rest.
        
        Returns
        -------
        float or ndarray
            Friction force [N].
        """
    def partials(self, v: typing.Any) -> dict:
        """
        Derivative of the friction force with respect to velocity (0 across sign jumps).
        
        Returns
        -------
        dict
            ``{'dF_dv': float or ndarray}``.
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def stribeck_level(self, v: typing.Any) -> typing.Any:
        """
        Rate-independent magnitude Fc + (Fs - Fc) exp(-(|v|/vs)^ds) [N].
        """
    @property
    def Fc(self) -> typing.Any:
        """
        Coulomb (kinetic) friction level [N]
        """
    @property
    def Fs(self) -> typing.Any:
        """
        breakaway (static) friction level, >= Fc [N]
        """
    @property
    def Fv(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def ds(self) -> typing.Any:
        """
        Stribeck shape exponent [-]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def vs(self) -> typing.Any:
        """
        Stribeck velocity [m/s]
        """
class Coulomb:
    """
    Coulomb friction with viscous term and stiction, eq. (1):
    
        F = Fc sign(v) + Fv v           while sliding (|v| > dv)
        F = clamp(f_applied, -Fs, Fs)   at rest (|v| <= dv, Karnopp band)
    
    Parameters
    ----------
    Fc : float, default 1.0 [N]
        kinetic (Coulomb) friction level; allowed [0, inf).
    Fs : float, default 1.5 [N]
        breakaway (static) friction level, >= Fc; allowed [0, inf).
    Fv : float, default 0.0 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    dv : float, default 0.0 [m/s]
        Karnopp zero-velocity band: |v| <= dv counts as rest (0: only v = 0); allowed [0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    name: typing.ClassVar[str] = 'coulomb'
    nz: typing.ClassVar[int] = 0
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def force(self, v: typing.Any, q: typing.Any = 0.0, f_applied: typing.Any = 0.0) -> typing.Any:
        """
        Friction force; all arguments broadcast against each other.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        q : float or array_like, default 0
            Position [m] (used by position-dependent models).
        f_applied : float or array_like, default 0
            Sum of the non-friction forces on the body [N]; models with stiction balance it at rest.
        
        Returns
        -------
        float or ndarray
            Friction force [N].
        """
    def partials(self, v: typing.Any) -> dict:
        """
        Derivative of the friction force with respect to velocity (0 across sign jumps).
        
        Returns
        -------
        dict
            ``{'dF_dv': float or ndarray}``.
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def sticks(self, v: typing.Any, f_applied: typing.Any) -> typing.Any:
        """
        Whether a body at velocity v (within the rest band) under force f_applied stays stuck (|f| <= Fs).
        """
    @property
    def Fc(self) -> typing.Any:
        """
        kinetic (Coulomb) friction level [N]
        """
    @property
    def Fs(self) -> typing.Any:
        """
        breakaway (static) friction level, >= Fc [N]
        """
    @property
    def Fv(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def dv(self) -> typing.Any:
        """
        Karnopp zero-velocity band: |v| <= dv counts as rest (0: only v = 0) [m/s]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
class StickSlip:
    """
    Composite stick-slip friction, eq. (5)-(6):
    
        F = [tau_st - tau_c (1 - exp(-T0 |v|)) + tau_pm(q)] sign(v) + k_vis v   (sliding)
        F = clamp(f_applied, -Fb(q), Fb(q)),  Fb(q) = tau_st + tau_pm(q)       (at rest)
        tau_pm(q) = beta1 sin(beta2 q + beta3)
    
    steady_force(v) averages tau_pm over position (its mean is zero).
    
    Parameters
    ----------
    tau_st : float, default 1.5 [N]
        maximum static friction; allowed [0, inf).
    k_vis : float, default 0.4 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    tau_c : float, default 0.5 [N]
        Stribeck drop below tau_st, <= tau_st; allowed [0, inf).
    T0 : float, default 1000.0 [s/m]
        rate of the Stribeck drop (1 / Stribeck velocity); allowed (0, inf).
    beta1 : float, default 0.1 [N]
        amplitude of the position-dependent friction, <= tau_st - tau_c; allowed [0, inf).
    beta2 : float, default 1.0 [rad/m]
        spatial frequency of the position-dependent friction; allowed (-inf, inf).
    beta3 : float, default 0.0 [rad]
        phase of the position-dependent friction; allowed (-inf, inf).
    dv : float, default 0.0 [m/s]
        Karnopp zero-velocity band: |v| <= dv counts as rest (0: only v = 0); allowed [0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    name: typing.ClassVar[str] = 'stick-slip'
    nz: typing.ClassVar[int] = 0
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def breakaway(self, q: typing.Any) -> typing.Any:
        """
        Breakaway level at position q, tau_st + tau_pm(q) [N].
        """
    def dforce_dq(self, v: typing.Any, q: typing.Any) -> typing.Any:
        """
        Derivative of the sliding friction force with respect to position.
        """
    def force(self, v: typing.Any, q: typing.Any = 0.0, f_applied: typing.Any = 0.0) -> typing.Any:
        """
        Friction force; all arguments broadcast against each other.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        q : float or array_like, default 0
            Position [m] (used by position-dependent models).
        f_applied : float or array_like, default 0
            Sum of the non-friction forces on the body [N]; models with stiction balance it at rest.
        
        Returns
        -------
        float or ndarray
            Friction force [N].
        """
    def partials(self, v: typing.Any) -> dict:
        """
        Derivative of the friction force with respect to velocity (0 across sign jumps).
        
        Returns
        -------
        dict
            ``{'dF_dv': float or ndarray}``.
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def sticks(self, v: typing.Any, q: typing.Any, f_applied: typing.Any) -> typing.Any:
        """
        Whether a body at rest at position q under force f_applied stays stuck.
        """
    def tau_pm(self, q: typing.Any) -> typing.Any:
        """
        Position-dependent friction of eq. (6) [N].
        """
    @property
    def T0(self) -> typing.Any:
        """
        rate of the Stribeck drop (1 / Stribeck velocity) [s/m]
        """
    @property
    def beta1(self) -> typing.Any:
        """
        amplitude of the position-dependent friction, <= tau_st - tau_c [N]
        """
    @property
    def beta2(self) -> typing.Any:
        """
        spatial frequency of the position-dependent friction [rad/m]
        """
    @property
    def beta3(self) -> typing.Any:
        """
        phase of the position-dependent friction [rad]
        """
    @property
    def dv(self) -> typing.Any:
        """
        Karnopp zero-velocity band: |v| <= dv counts as rest (0: only v = 0) [m/s]
        """
    @property
    def k_vis(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def tau_c(self) -> typing.Any:
        """
        Stribeck drop below tau_st, <= tau_st [N]
        """
    @property
    def tau_st(self) -> typing.Any:
        """
        maximum static friction [N]
        """
class Dahl:
    """
    Dahl dynamic friction, eq. (2); the internal state is the friction force itself:
    
        dF/dt = sigma0 |u|^delta sign(u) v,   u = 1 - (F/Fc) sign(v)
    
    Parameters
    ----------
    sigma0 : float, default 100000.0 [N/m]
        rest stiffness after a velocity reversal; allowed (0, inf).
    Fc : float, default 1.0 [N]
        steady sliding friction level; allowed (0, inf).
    delta : float, default 1.0
        shape exponent of the pre-sliding hysteresis; allowed (0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    name: typing.ClassVar[str] = 'dahl'
    nz: typing.ClassVar[int] = 1
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def displacement_response(self, x: typing.Any, t: typing.Any = None, z0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed displacement history (position-driven
        hysteresis).
        
        The displacement is taken piecewise linear between samples, so the velocity is constant on
        each interval and every interval is one exact step. The force at a sample uses the velocity
        of the interval ending there.
        
        Parameters
        ----------
        x : array_like, shape (n,)
            Displacement samples [m].
        t : array_like, shape (n,), optional
            Strictly increasing sample times [s]; default 0, 1, 2, ...
            (rate-independent models such as MaxwellSlip do not depend on it).
        z0 : float, default 0
            Initial internal state (the friction force F [N]).
        
        Returns
        -------
        z : ndarray, shape (n,)
            Internal state at the samples.
        F : ndarray, shape (n,)
            Friction force at the samples [N].
        """
    def dz(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Time derivative of the internal state, for use with any ODE solver (e.g. scipy's solve_ivp).
        
        Parameters
        ----------
        z : float or array_like
            Internal state: the friction force F [N].
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            dz/dt.
        """
    def force(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Friction force for internal state z at velocity v (broadcast).
        
        Parameters
        ----------
        z : float or array_like
            Internal state: the friction force F [N].
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Friction force [N].
        """
    def partials(self, z: typing.Any, v: typing.Any) -> dict:
        """
        Partial derivatives of dz/dt and F (a Jacobian for implicit solvers; 0 across sign jumps).
        
        Returns
        -------
        dict
            Keys ``ddz_dz``, ``ddz_dv``, ``dF_dz``, ``dF_dv``, each float or ndarray.
        """
    def response(self, t: typing.Any, v: typing.Any, z0: typing.SupportsFloat | typing.SupportsIndex = 0.0, substeps: typing.SupportsInt | typing.SupportsIndex = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed velocity history.
        
        The velocity is taken piecewise linear between samples. Each step solves the state equation
        exactly with the velocity frozen at the step's midpoint (an exponential-midpoint scheme):
        unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for
        constant velocity, and second order in the step for smoothly varying velocity.
        
        Parameters
        ----------
        t : array_like, shape (n,)
            Strictly increasing sample times [s].
        v : array_like, shape (n,)
            Velocity at those times [m/s].
        z0 : float, default 0
            Initial internal state (the friction force F [N]).
        substeps : int, default 1
            Exact steps per sample interval (more for coarse sampling).
        
        Returns
        -------
        z : ndarray, shape (n,)
            Internal state at the sample times.
        F : ndarray, shape (n,)
            Friction force at the sample times [N].
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def steady_state(self, v: typing.Any) -> typing.Any:
        """
        Internal state reached in steady sliding at constant velocity v.
        """
    @property
    def Fc(self) -> typing.Any:
        """
        steady sliding friction level [N]
        """
    @property
    def delta(self) -> typing.Any:
        """
        shape exponent of the pre-sliding hysteresis [-]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def sigma0(self) -> typing.Any:
        """
        rest stiffness after a velocity reversal [N/m]
        """
class LuGre:
    """
    LuGre dynamic friction, eq. (4)/(22)-(23) (Canudas de Wit et al. 1995):
    
        dz/dt = v - sigma0 |v| z / g(v),   g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2)
        F = sigma0 z + sigma1(v) dz/dt + sigma2 v,   sigma1(v) = sigma1 exp(-(v/vd)^2) (vd = inf: sigma1)
    
    Parameters
    ----------
    sigma0 : float, default 100000.0 [N/m]
        bristle stiffness; allowed (0, inf).
    sigma1 : float, default 316.22776601683796 [N s/m]
        bristle (micro-)damping; allowed [0, inf).
    sigma2 : float, default 0.4 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    Fc : float, default 1.0 [N]
        Coulomb (kinetic) friction level; allowed (0, inf).
    Fs : float, default 1.5 [N]
        stiction (breakaway) level, >= Fc; allowed (0, inf).
    vs : float, default 0.001 [m/s]
        Stribeck velocity; allowed (0, inf).
    vd : float, default float('inf') [m/s]
        velocity scale of the passive damping sigma1 exp(-(v/vd)^2); inf: constant sigma1; allowed (0, inf].
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    name: typing.ClassVar[str] = 'lugre'
    nz: typing.ClassVar[int] = 1
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def damping(self, v: typing.Any) -> typing.Any:
        """
        Velocity-dependent bristle damping sigma1(v) [N s/m] (constant sigma1 when vd = inf).
        """
    def displacement_response(self, x: typing.Any, t: typing.Any = None, z0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed displacement history (position-driven
        hysteresis).
        
        The displacement is taken piecewise linear between samples, so the velocity is constant on
        each interval and every interval is one exact step. The force at a sample uses the velocity
        of the interval ending there.
        
        Parameters
        ----------
        x : array_like, shape (n,)
            Displacement samples [m].
        t : array_like, shape (n,), optional
            Strictly increasing sample times [s]; default 0, 1, 2, ...
            (rate-independent models such as MaxwellSlip do not depend on it).
        z0 : float, default 0
            Initial internal state (the mean bristle deflection z [m]).
        
        Returns
        -------
        z : ndarray, shape (n,)
            Internal state at the samples.
        F : ndarray, shape (n,)
            Friction force at the samples [N].
        """
    def dz(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Time derivative of the internal state, for use with any ODE solver (e.g. scipy's solve_ivp).
        
        Parameters
        ----------
        z : float or array_like
            Internal state: the mean bristle deflection z [m].
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            dz/dt.
        """
    def force(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Friction force for internal state z at velocity v (broadcast).
        
        Parameters
        ----------
        z : float or array_like
            Internal state: the mean bristle deflection z [m].
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Friction force [N].
        """
    def g(self, v: typing.Any) -> typing.Any:
        """
        Stribeck level g(v) of eq. (23) [N].
        """
    def partials(self, z: typing.Any, v: typing.Any) -> dict:
        """
        Partial derivatives of dz/dt and F (a Jacobian for implicit solvers; 0 across sign jumps).
        
        Returns
        -------
        dict
            Keys ``ddz_dz``, ``ddz_dv``, ``dF_dz``, ``dF_dv``, each float or ndarray.
        """
    def response(self, t: typing.Any, v: typing.Any, z0: typing.SupportsFloat | typing.SupportsIndex = 0.0, substeps: typing.SupportsInt | typing.SupportsIndex = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed velocity history.
        
        The velocity is taken piecewise linear between samples. Each step solves the state equation
        exactly with the velocity frozen at the step's midpoint (an exponential-midpoint scheme):
        unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for
        constant velocity, and second order in the step for smoothly varying velocity.
        
        Parameters
        ----------
        t : array_like, shape (n,)
            Strictly increasing sample times [s].
        v : array_like, shape (n,)
            Velocity at those times [m/s].
        z0 : float, default 0
            Initial internal state (the mean bristle deflection z [m]).
        substeps : int, default 1
            Exact steps per sample interval (more for coarse sampling).
        
        Returns
        -------
        z : ndarray, shape (n,)
            Internal state at the sample times.
        F : ndarray, shape (n,)
            Friction force at the sample times [N].
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def steady_state(self, v: typing.Any) -> typing.Any:
        """
        Internal state reached in steady sliding at constant velocity v.
        """
    @property
    def Fc(self) -> typing.Any:
        """
        Coulomb (kinetic) friction level [N]
        """
    @property
    def Fs(self) -> typing.Any:
        """
        stiction (breakaway) level, >= Fc [N]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def sigma0(self) -> typing.Any:
        """
        bristle stiffness [N/m]
        """
    @property
    def sigma1(self) -> typing.Any:
        """
        bristle (micro-)damping [N s/m]
        """
    @property
    def sigma2(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def vd(self) -> typing.Any:
        """
        velocity scale of the passive damping sigma1 exp(-(v/vd)^2); inf: constant sigma1 [m/s]
        """
    @property
    def vs(self) -> typing.Any:
        """
        Stribeck velocity [m/s]
        """
class ElastoPlastic:
    """
    Elasto-plastic friction (Dupont, Hayward, Armstrong-Helouvry, Altpeter 2002): LuGre's
    bristle, purely elastic below the break-away deflection z_ba, so that forces below
    sigma0 z_ba cause no drift:
    
        dz/dt = v - alpha(z, v) |v| z / z_ss(v),   z_ss(v) = g(v) / sigma0
        F = sigma0 z + sigma1 dz/dt + sigma2 v
        alpha = 0 for |z| <= z_ba or sign(z) != sign(v), 1 for |z| >= z_ss, a half sine between
    
    Parameters
    ----------
    sigma0 : float, default 100000.0 [N/m]
        bristle stiffness; allowed (0, inf).
    sigma1 : float, default 316.22776601683796 [N s/m]
        bristle (micro-)damping; allowed [0, inf).
    sigma2 : float, default 0.4 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    Fc : float, default 1.0 [N]
        Coulomb (kinetic) friction level; allowed (0, inf).
    Fs : float, default 1.5 [N]
        stiction (breakaway) level, >= Fc; allowed (0, inf).
    vs : float, default 0.001 [m/s]
        Stribeck velocity; allowed (0, inf).
    z_ba : float, default 9e-06 [m]
        break-away deflection: purely elastic below it, < Fc/sigma0; allowed [0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    name: typing.ClassVar[str] = 'elasto-plastic'
    nz: typing.ClassVar[int] = 1
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def alpha(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        The switch alpha(z, v) in [0, 1] (0: purely elastic).
        """
    def displacement_response(self, x: typing.Any, t: typing.Any = None, z0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed displacement history (position-driven
        hysteresis).
        
        The displacement is taken piecewise linear between samples, so the velocity is constant on
        each interval and every interval is one exact step. The force at a sample uses the velocity
        of the interval ending there.
        
        Parameters
        ----------
        x : array_like, shape (n,)
            Displacement samples [m].
        t : array_like, shape (n,), optional
            Strictly increasing sample times [s]; default 0, 1, 2, ...
            (rate-independent models such as MaxwellSlip do not depend on it).
        z0 : float, default 0
            Initial internal state (the mean bristle deflection z [m]).
        
        Returns
        -------
        z : ndarray, shape (n,)
            Internal state at the samples.
        F : ndarray, shape (n,)
            Friction force at the samples [N].
        """
    def dz(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Time derivative of the internal state, for use with any ODE solver (e.g. scipy's solve_ivp).
        
        Parameters
        ----------
        z : float or array_like
            Internal state: the mean bristle deflection z [m].
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            dz/dt.
        """
    def force(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Friction force for internal state z at velocity v (broadcast).
        
        Parameters
        ----------
        z : float or array_like
            Internal state: the mean bristle deflection z [m].
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Friction force [N].
        """
    def g(self, v: typing.Any) -> typing.Any:
        """
        Stribeck level g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2) [N].
        """
    def partials(self, z: typing.Any, v: typing.Any) -> dict:
        """
        Partial derivatives of dz/dt and F (a Jacobian for implicit solvers; 0 across sign jumps).
        
        Returns
        -------
        dict
            Keys ``ddz_dz``, ``ddz_dv``, ``dF_dz``, ``dF_dv``, each float or ndarray.
        """
    def response(self, t: typing.Any, v: typing.Any, z0: typing.SupportsFloat | typing.SupportsIndex = 0.0, substeps: typing.SupportsInt | typing.SupportsIndex = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed velocity history.
        
        The velocity is taken piecewise linear between samples. Each step solves the state equation
        exactly with the velocity frozen at the step's midpoint (an exponential-midpoint scheme):
        unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for
        constant velocity, and second order in the step for smoothly varying velocity.
        
        Parameters
        ----------
        t : array_like, shape (n,)
            Strictly increasing sample times [s].
        v : array_like, shape (n,)
            Velocity at those times [m/s].
        z0 : float, default 0
            Initial internal state (the mean bristle deflection z [m]).
        substeps : int, default 1
            Exact steps per sample interval (more for coarse sampling).
        
        Returns
        -------
        z : ndarray, shape (n,)
            Internal state at the sample times.
        F : ndarray, shape (n,)
            Friction force at the sample times [N].
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def steady_state(self, v: typing.Any) -> typing.Any:
        """
        Internal state reached in steady sliding at constant velocity v.
        """
    def z_ss(self, v: typing.Any) -> typing.Any:
        """
        Steady deflection z_ss(v) = g(v) / sigma0 [m].
        """
    @property
    def Fc(self) -> typing.Any:
        """
        Coulomb (kinetic) friction level [N]
        """
    @property
    def Fs(self) -> typing.Any:
        """
        stiction (breakaway) level, >= Fc [N]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def sigma0(self) -> typing.Any:
        """
        bristle stiffness [N/m]
        """
    @property
    def sigma1(self) -> typing.Any:
        """
        bristle (micro-)damping [N s/m]
        """
    @property
    def sigma2(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def vs(self) -> typing.Any:
        """
        Stribeck velocity [m/s]
        """
    @property
    def z_ba(self) -> typing.Any:
        """
        break-away deflection: purely elastic below it, < Fc/sigma0 [m]
        """
class MaxwellSlip:
    """
    Maxwell-slip friction (Lampaert, Al-Bender, Swevers 2003): n elasto-slide elements in
    parallel, each a spring k_i whose block slips at the force W_i. Rate-independent hysteresis
    with return-point memory; the states are the element forces F_i:
    
        dF_i/dt = k_i v while sign(v) F_i < W_i, else 0
        F = sum F_i + sigma2 v
    
    At most 8 elements (the capacity of this build).
    
    Parameters
    ----------
    k : array_like, default [50000.0,25000.0,16666.666666666668,12500.0] [N/m]
        element stiffnesses k_i (1 to the capacity, as many as W); allowed (0, inf).
    W : array_like, default [0.375,0.375,0.375,0.375] [N]
        element saturation (slip) forces W_i; allowed (0, inf).
    sigma2 : float, default 0.0 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    capacity: typing.ClassVar[int] = 8
    name: typing.ClassVar[str] = 'maxwell-slip'
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def displacement_response(self, x: typing.Any, t: typing.Any = None, z0: typing.Any = None) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed displacement history (position-driven
        hysteresis).
        
        The displacement is taken piecewise linear between samples, so the velocity is constant on
        each interval and every interval is one exact step. The force at a sample uses the velocity
        of the interval ending there.
        
        Parameters
        ----------
        x : array_like, shape (n,)
            Displacement samples [m].
        t : array_like, shape (n,), optional
            Strictly increasing sample times [s]; default 0, 1, 2, ...
            (rate-independent models such as MaxwellSlip do not depend on it).
        z0 : array_like, shape (nz,), optional
            Initial internal states; default all zero.
        
        Returns
        -------
        z : ndarray, shape (n, nz)
            Internal states at the samples.
        F : ndarray, shape (n,)
            Friction force at the samples [N].
        """
    def dz(self, z: typing.Any, v: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Time derivative of the internal states (shape (..., nz)), for use with any ODE solver.
        """
    def force(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Friction force for internal states z at velocity v.
        
        Parameters
        ----------
        z : array_like, shape (..., nz)
            Internal states (see state_names); the leading axes broadcast against v.
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Friction force [N], shape of the broadcast.
        """
    def partials(self, z: typing.Any, v: typing.Any) -> dict:
        """
        Partial derivatives of dz/dt and F within the current element modes.
        
        Returns
        -------
        dict
            ``ddz_dz`` (..., nz, nz), ``ddz_dv`` (..., nz), ``dF_dz`` (..., nz), ``dF_dv`` (...).
        """
    def response(self, t: typing.Any, v: typing.Any, z0: typing.Any = None, substeps: typing.SupportsInt | typing.SupportsIndex = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal states and friction force along a prescribed velocity history.
        
        The velocity is taken piecewise linear between samples. Each step solves the state equation
        with the velocity frozen at the step's midpoint (an exponential-midpoint scheme; exact steps
        for LuGre, Dahl, Maxwell-slip and GMS, see docs/friction.md for the elasto-plastic band):
        unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for
        constant velocity, and second order in the step for smoothly varying velocity.
        
        Parameters
        ----------
        t : array_like, shape (n,)
            Strictly increasing sample times [s].
        v : array_like, shape (n,)
            Velocity at those times [m/s].
        z0 : array_like, shape (nz,), optional
            Initial internal states; default all zero (unloaded, every element sticking).
        substeps : int, default 1
            Exact steps per sample interval.
        
        Returns
        -------
        z : ndarray, shape (n, nz)
            Internal states at the sample times.
        F : ndarray, shape (n,)
            Friction force at the sample times [N].
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def steady_state(self, v: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Internal states reached in steady sliding at constant velocity v (shape (..., nz)).
        """
    @property
    def W(self) -> typing.Any:
        """
        element saturation (slip) forces W_i [N]
        """
    @property
    def elements(self) -> int:
        """
        Number of elements n.
        """
    @property
    def k(self) -> typing.Any:
        """
        element stiffnesses k_i (1 to the capacity, as many as W) [N/m]
        """
    @property
    def nz(self) -> int:
        """
        Number of internal states in use (per element: the force, and for Gms its mode).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def sigma2(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def state_names(self) -> list[str]:
        """
        Names of the internal states, in order (as the trace columns of a simulation).
        """
    @property
    def total_level(self) -> float:
        """
        sum W_i, the steady sliding level [N].
        """
class Gms:
    """
    Generalized Maxwell-slip friction, GMS (Al-Bender, Lampaert, Swevers 2005): n Maxwell-slip
    elements whose slip levels follow a Stribeck curve s(v), with a slip law that makes the
    force lag the curve. States per element: the force F_i and its mode m_i (0 stick, +-1 slip):
    
        s(v) = Fc + (Fs - Fc) exp(-(|v|/vs)^ds)
        stick: dF_i/dt = k_i v until sign(v) F_i reaches alpha_i s(v)
        slip:  dF_i/dt = C (m_i alpha_i - F_i / s(v)) until v goes through zero
        F = sum F_i + (sigma1 / sum k_i) sum dF_i/dt + sigma2 v
    
    The modes change only at events: response() switches them itself; to integrate dz
    yourself, call settle(z, v) after every step (or at the roots of mode_roots).
    
    At most 8 elements (the capacity of this build).
    
    Parameters
    ----------
    k : array_like, default [50000.0,25000.0,16666.666666666668,12500.0] [N/m]
        element stiffnesses k_i (1 to the capacity, as many as alpha); allowed (0, inf).
    alpha : array_like, default [0.25,0.25,0.25,0.25]
        element shares alpha_i of the Stribeck curve, summing to 1; allowed (0, inf).
    C : float, default 20.0 [N/s]
        attraction parameter: rate of the slip law (frictional lag s(v)/C); allowed (0, inf).
    Fc : float, default 1.0 [N]
        Coulomb level of the Stribeck curve; allowed (0, inf).
    Fs : float, default 1.5 [N]
        static level of the Stribeck curve, >= Fc; allowed (0, inf).
    vs : float, default 0.001 [m/s]
        Stribeck velocity; allowed (0, inf).
    ds : float, default 2.0
        Stribeck exponent; allowed (0, inf).
    sigma1 : float, default 0.0 [N s/m]
        damping of the stuck contact, shared by the elements as k_i/K; allowed [0, inf).
    sigma2 : float, default 0.4 [N s/m]
        viscous friction coefficient; allowed [0, inf).
    
    Notes
    -----
    F is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.
    Invalid values raise ValueError naming the field; unknown names raise KeyError.
    """
    capacity: typing.ClassVar[int] = 8
    name: typing.ClassVar[str] = 'gms'
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def displacement_response(self, x: typing.Any, t: typing.Any = None, z0: typing.Any = None) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal state and friction force along a prescribed displacement history (position-driven
        hysteresis).
        
        The displacement is taken piecewise linear between samples, so the velocity is constant on
        each interval and every interval is one exact step. The force at a sample uses the velocity
        of the interval ending there.
        
        Parameters
        ----------
        x : array_like, shape (n,)
            Displacement samples [m].
        t : array_like, shape (n,), optional
            Strictly increasing sample times [s]; default 0, 1, 2, ...
            (rate-independent models such as MaxwellSlip do not depend on it).
        z0 : array_like, shape (nz,), optional
            Initial internal states; default all zero.
        
        Returns
        -------
        z : ndarray, shape (n, nz)
            Internal states at the samples.
        F : ndarray, shape (n,)
            Friction force at the samples [N].
        """
    def dz(self, z: typing.Any, v: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Time derivative of the internal states (shape (..., nz)), for use with any ODE solver.
        """
    def force(self, z: typing.Any, v: typing.Any) -> typing.Any:
        """
        Friction force for internal states z at velocity v.
        
        Parameters
        ----------
        z : array_like, shape (..., nz)
            Internal states (see state_names); the leading axes broadcast against v.
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Friction force [N], shape of the broadcast.
        """
    def mode_roots(self, z: typing.Any, v: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        One function per element that crosses zero downwards at its next mode change (for an ODE
        solver's event location): alpha_i s(v) - |F_i| while sticking, m_i v while slipping.
        """
    def partials(self, z: typing.Any, v: typing.Any) -> dict:
        """
        Partial derivatives of dz/dt and F within the current element modes.
        
        Returns
        -------
        dict
            ``ddz_dz`` (..., nz, nz), ``ddz_dv`` (..., nz), ``dF_dz`` (..., nz), ``dF_dv`` (...).
        """
    def response(self, t: typing.Any, v: typing.Any, z0: typing.Any = None, substeps: typing.SupportsInt | typing.SupportsIndex = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Internal states and friction force along a prescribed velocity history.
        
        The velocity is taken piecewise linear between samples. Each step solves the state equation
        with the velocity frozen at the step's midpoint (an exponential-midpoint scheme; exact steps
        for LuGre, Dahl, Maxwell-slip and GMS, see docs/friction.md for the elasto-plastic band):
        unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for
        constant velocity, and second order in the step for smoothly varying velocity.
        
        Parameters
        ----------
        t : array_like, shape (n,)
            Strictly increasing sample times [s].
        v : array_like, shape (n,)
            Velocity at those times [m/s].
        z0 : array_like, shape (nz,), optional
            Initial internal states; default all zero (unloaded, every element sticking).
        substeps : int, default 1
            Exact steps per sample interval.
        
        Returns
        -------
        z : ndarray, shape (n, nz)
            Internal states at the sample times.
        F : ndarray, shape (n,)
            Friction force at the sample times [N].
        """
    def s(self, v: typing.Any) -> typing.Any:
        """
        The Stribeck curve s(v) [N].
        """
    def settle(self, z: typing.Any, v: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        States with the element modes re-decided at velocity v: a slipping element whose velocity
        has reversed sticks, a sticking one at its slip level slips (its force set to the level).
        """
    def steady_force(self, v: typing.Any) -> typing.Any:
        """
        Friction in steady sliding at constant velocity.
        
        Parameters
        ----------
        v : float or array_like
            Velocity [m/s].
        
        Returns
        -------
        float or ndarray
            Steady friction force [N], same shape as `v`.
        """
    def steady_state(self, v: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Internal states reached in steady sliding at constant velocity v (shape (..., nz)).
        """
    @property
    def C(self) -> typing.Any:
        """
        attraction parameter: rate of the slip law (frictional lag s(v)/C) [N/s]
        """
    @property
    def Fc(self) -> typing.Any:
        """
        Coulomb level of the Stribeck curve [N]
        """
    @property
    def Fs(self) -> typing.Any:
        """
        static level of the Stribeck curve, >= Fc [N]
        """
    @property
    def alpha(self) -> typing.Any:
        """
        element shares alpha_i of the Stribeck curve, summing to 1 [-]
        """
    @property
    def ds(self) -> typing.Any:
        """
        Stribeck exponent [-]
        """
    @property
    def elements(self) -> int:
        """
        Number of elements n.
        """
    @property
    def k(self) -> typing.Any:
        """
        element stiffnesses k_i (1 to the capacity, as many as alpha) [N/m]
        """
    @property
    def nz(self) -> int:
        """
        Number of internal states in use (per element: the force, and for Gms its mode).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def sigma1(self) -> typing.Any:
        """
        damping of the stuck contact, shared by the elements as k_i/K [N s/m]
        """
    @property
    def sigma2(self) -> typing.Any:
        """
        viscous friction coefficient [N s/m]
        """
    @property
    def state_names(self) -> list[str]:
        """
        Names of the internal states, in order (as the trace columns of a simulation).
        """
    @property
    def vs(self) -> typing.Any:
        """
        Stribeck velocity [m/s]
        """
class InductionMotor:
    """
    Field-oriented induction motor with friction, eq. (21)-(23):
    
        x1' = x2,  x2' = (K_T x3 - F - tau_l)/J,  x3' = a1 x2 + a2 x3 + b u
    
    State [angle, speed, current, friction states...]; d is the load torque tau_l.
    
    Parameters
    ----------
    friction : LuGre, Dahl, Coulomb, Stribeck, StickSlip, ElastoPlastic, MaxwellSlip or Gms, optional
        Friction model acting on the velocity state; default LuGre with its default parameters. The state holds the
        friction model's states last: for MaxwellSlip and Gms room for all of their capacity
        (unused element states stay 0).
    J : float, default 0.01 [kg m^2]
        rotor inertia; allowed (0, inf).
    K_T : float, default 1.0 [N m/A]
        torque constant; allowed (0, inf).
    a1 : float, default -50.0 [A/rad]
        speed coupling of the current loop (-K_e/L); allowed (-inf, inf).
    a2 : float, default -100.0 [1/s]
        current-loop pole (-R/L); allowed (-inf, inf).
    b : float, default 50.0 [A/(V s)]
        voltage-to-current-rate gain (1/L); allowed (0, inf).
    x10 : float, default 0.0 [rad]
        initial rotor angle; allowed (-inf, inf).
    x20 : float, default 0.0 [rad/s]
        initial rotor speed; allowed (-inf, inf).
    x30 : float, default 0.0 [A]
        initial stator current; allowed (-inf, inf).
    """
    name: typing.ClassVar[str] = 'induction-motor'
    def __init__(self, friction: typing.Any = None, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def deriv(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Right-hand side dx/dt of the plant ODE.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def friction_force(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Friction force (or torque) opposing the motion at this state.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        float
        """
    def initial_state(self) -> typing.Any:
        """
        Initial state from the parameters (friction states start at zero).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def jacobian(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Jacobian d(dx/dt)/dx (analytic; central differences for ChainedPlant).
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx, nx)
        """
    def nominal_gains(self) -> typing.Any:
        """
        The g_i of eq. (7) at nominal parameters (x_i' = f_i + g_i x_{i+1}; the last multiplies u).
        
        Returns
        -------
        ndarray, shape (n_chain,)
        """
    @property
    def J(self) -> typing.Any:
        """
        rotor inertia [kg m^2]
        """
    @property
    def K_T(self) -> typing.Any:
        """
        torque constant [N m/A]
        """
    @property
    def a1(self) -> typing.Any:
        """
        speed coupling of the current loop (-K_e/L) [A/rad]
        """
    @property
    def a2(self) -> typing.Any:
        """
        current-loop pole (-R/L) [1/s]
        """
    @property
    def b(self) -> typing.Any:
        """
        voltage-to-current-rate gain (1/L) [A/(V s)]
        """
    @property
    def friction(self) -> typing.Any:
        """
        The friction model (a copy).
        """
    @property
    def n_chain(self) -> typing.Any:
        """
        Number of chained states x_1..x_j a controller measures (eq. 7's j).
        """
    @property
    def nx(self) -> typing.Any:
        """
        Number of states (chained states plus friction states).
        """
    @property
    def nz(self) -> int:
        """
        Number of friction states at the end of the state vector.
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def x10(self) -> typing.Any:
        """
        initial rotor angle [rad]
        """
    @property
    def x20(self) -> typing.Any:
        """
        initial rotor speed [rad/s]
        """
    @property
    def x30(self) -> typing.Any:
        """
        initial stator current [A]
        """
class CoulombMass:
    """
    Mass on a spring with dry friction, eq. (18)-(19) (dimensionless):
    
        x1' = x2,  x2' = (-F - alpha x1 + tau_l + u)/m
    
    F is evaluated at the velocity x2, with f_applied = u + tau_l - alpha x1 for stiction; d is tau_l.
    
    Parameters
    ----------
    friction : LuGre, Dahl, Coulomb, Stribeck, StickSlip, ElastoPlastic, MaxwellSlip or Gms, optional
        Friction model acting on the velocity state; default Coulomb (with stiction) with its default parameters. The state holds the
        friction model's states last: for MaxwellSlip and Gms room for all of their capacity
        (unused element states stay 0).
    m : float, default 1.0
        mass; allowed (0, inf).
    alpha : float, default 1.0
        linear spring stiffness; allowed [0, inf).
    x10 : float, default 0.0
        initial position x1(0); allowed (-inf, inf).
    x20 : float, default 0.0
        initial velocity x2(0); allowed (-inf, inf).
    """
    name: typing.ClassVar[str] = 'coulomb-mass'
    def __init__(self, friction: typing.Any = None, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def deriv(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Right-hand side dx/dt of the plant ODE.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def friction_force(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Friction force (or torque) opposing the motion at this state.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        float
        """
    def initial_state(self) -> typing.Any:
        """
        Initial state from the parameters (friction states start at zero).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def jacobian(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Jacobian d(dx/dt)/dx (analytic; central differences for ChainedPlant).
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx, nx)
        """
    def nominal_gains(self) -> typing.Any:
        """
        The g_i of eq. (7) at nominal parameters (x_i' = f_i + g_i x_{i+1}; the last multiplies u).
        
        Returns
        -------
        ndarray, shape (n_chain,)
        """
    @property
    def alpha(self) -> typing.Any:
        """
        linear spring stiffness [-]
        """
    @property
    def friction(self) -> typing.Any:
        """
        The friction model (a copy).
        """
    @property
    def m(self) -> typing.Any:
        """
        mass [-]
        """
    @property
    def n_chain(self) -> typing.Any:
        """
        Number of chained states x_1..x_j a controller measures (eq. 7's j).
        """
    @property
    def nx(self) -> typing.Any:
        """
        Number of states (chained states plus friction states).
        """
    @property
    def nz(self) -> int:
        """
        Number of friction states at the end of the state vector.
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def x10(self) -> typing.Any:
        """
        initial position x1(0) [-]
        """
    @property
    def x20(self) -> typing.Any:
        """
        initial velocity x2(0) [-]
        """
class Pendulum:
    """
    Pendulum with viscous and Coulomb friction, eq. (20):
    
        x1' = x2,  x2' = -g sin(x1)/l - v_s x2/J - p_s sign(x2)/J + tau_d + u/J,  J = m l^2
    
    d is tau_d (an angular acceleration, as printed).
    
    Parameters
    ----------
    m : float, default 1.0 [kg]
        pendulum mass; allowed (0, inf).
    l : float, default 1.0 [m]
        distance from the pivot to the centre of gravity; allowed (0, inf).
    g : float, default 9.81 [m/s^2]
        gravitational acceleration; allowed [0, inf).
    v_s : float, default 0.2 [N m s/rad]
        viscous friction coefficient; allowed [0, inf).
    p_s : float, default 0.5 [N m]
        Coulomb friction torque; allowed [0, inf).
    x10 : float, default 0.0 [rad]
        initial angle; allowed (-inf, inf).
    x20 : float, default 0.0 [rad/s]
        initial angular velocity; allowed (-inf, inf).
    """
    name: typing.ClassVar[str] = 'pendulum'
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def deriv(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Right-hand side dx/dt of the plant ODE.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def friction_force(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Friction force (or torque) opposing the motion at this state.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        float
        """
    def initial_state(self) -> typing.Any:
        """
        Initial state from the parameters (friction states start at zero).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def jacobian(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Jacobian d(dx/dt)/dx (analytic; central differences for ChainedPlant).
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx, nx)
        """
    def nominal_gains(self) -> typing.Any:
        """
        The g_i of eq. (7) at nominal parameters (x_i' = f_i + g_i x_{i+1}; the last multiplies u).
        
        Returns
        -------
        ndarray, shape (n_chain,)
        """
    @property
    def g(self) -> typing.Any:
        """
        gravitational acceleration [m/s^2]
        """
    @property
    def inertia(self) -> float:
        """
        Moment of inertia J = m l^2 [kg m^2].
        """
    @property
    def l(self) -> typing.Any:
        """
        distance from the pivot to the centre of gravity [m]
        """
    @property
    def m(self) -> typing.Any:
        """
        pendulum mass [kg]
        """
    @property
    def n_chain(self) -> typing.Any:
        """
        Number of chained states x_1..x_j a controller measures (eq. 7's j).
        """
    @property
    def nx(self) -> typing.Any:
        """
        Number of states (chained states plus friction states).
        """
    @property
    def p_s(self) -> typing.Any:
        """
        Coulomb friction torque [N m]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def v_s(self) -> typing.Any:
        """
        viscous friction coefficient [N m s/rad]
        """
    @property
    def x10(self) -> typing.Any:
        """
        initial angle [rad]
        """
    @property
    def x20(self) -> typing.Any:
        """
        initial angular velocity [rad/s]
        """
class Maglev:
    """
    Magnet levitated over a superconductor with hysteresis, eq. (25)-(26):
    
        x1' = x2,  x2' = -delta x2 - x1 + x3 + tau_l + u,  x3' = -gamma (x3 - F(x1, x2))
        F = F0 exp(-x1) (1 - h(x2)),  h = mu1 (x2 >= eps), -mu2 (x2 <= -eps), linear between
    
    d is tau_l. See docs/scenarios.md for the reading of the printed (26).
    
    Parameters
    ----------
    delta : float, default 0.2
        mechanical damping coefficient; allowed [0, inf).
    gamma : float, default 10.0
        relaxation rate of the levitation force; allowed (0, inf).
    F0 : float, default 2.0
        maximum force between superconductor and magnet (zero gap); allowed [0, inf).
    mu1 : float, default 0.2
        hysteresis for x2 >= eps (force factor 1 - mu1), < 1; allowed (-inf, inf).
    mu2 : float, default 0.2
        hysteresis for x2 <= -eps (force factor 1 + mu2), > -1; allowed (-inf, inf).
    eps : float, default 0.01
        half-width of the linear band of the velocity switch; allowed (0, inf).
    x10 : float, default 0.0
        initial gap x1(0); allowed (-inf, inf).
    x20 : float, default 0.0
        initial velocity x2(0); allowed (-inf, inf).
    x30 : float, default 0.0
        initial levitation force x3(0); allowed (-inf, inf).
    """
    name: typing.ClassVar[str] = 'maglev'
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def deriv(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Right-hand side dx/dt of the plant ODE.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def friction_force(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Friction force (or torque) opposing the motion at this state.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        float
        """
    def hysteresis(self, v: typing.Any) -> typing.Any:
        """
        Velocity-direction switch h(v) of eq. (26).
        
        Parameters
        ----------
        v : float or array_like
            Velocity x2.
        
        Returns
        -------
        float or ndarray
        """
    def initial_state(self) -> typing.Any:
        """
        Initial state from the parameters (friction states start at zero).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def jacobian(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Jacobian d(dx/dt)/dx (analytic; central differences for ChainedPlant).
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx, nx)
        """
    def levitation_force(self, x1: typing.SupportsFloat | typing.SupportsIndex, x2: typing.Any) -> typing.Any:
        """
        Target force F(x1, x2) = F0 exp(-x1) (1 - h(x2)).
        
        Parameters
        ----------
        x1 : float
            Gap.
        x2 : float or array_like
            Velocity.
        
        Returns
        -------
        float or ndarray
        """
    def nominal_gains(self) -> typing.Any:
        """
        The g_i of eq. (7) at nominal parameters (x_i' = f_i + g_i x_{i+1}; the last multiplies u).
        
        Returns
        -------
        ndarray, shape (n_chain,)
        """
    @property
    def F0(self) -> typing.Any:
        """
        maximum force between superconductor and magnet (zero gap) [-]
        """
    @property
    def delta(self) -> typing.Any:
        """
        mechanical damping coefficient [-]
        """
    @property
    def eps(self) -> typing.Any:
        """
        half-width of the linear band of the velocity switch [-]
        """
    @property
    def gamma(self) -> typing.Any:
        """
        relaxation rate of the levitation force [-]
        """
    @property
    def mu1(self) -> typing.Any:
        """
        hysteresis for x2 >= eps (force factor 1 - mu1), < 1 [-]
        """
    @property
    def mu2(self) -> typing.Any:
        """
        hysteresis for x2 <= -eps (force factor 1 + mu2), > -1 [-]
        """
    @property
    def n_chain(self) -> typing.Any:
        """
        Number of chained states x_1..x_j a controller measures (eq. 7's j).
        """
    @property
    def nx(self) -> typing.Any:
        """
        Number of states (chained states plus friction states).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def x10(self) -> typing.Any:
        """
        initial gap x1(0) [-]
        """
    @property
    def x20(self) -> typing.Any:
        """
        initial velocity x2(0) [-]
        """
    @property
    def x30(self) -> typing.Any:
        """
        initial levitation force x3(0) [-]
        """
class ChainedPlant:
    """
    A plant in the chained form of eq. (7), defined by Python callables:
    
        x_i' = f_i(x) + g_i(x) x_{i+1}  (i < j),   x_j' = f_j(x) + g_j(x) u,   x_k' = f_k(x)  (k > j)
    
    Parameters
    ----------
    f : callable
        f(x, d) -> array of n drift terms (d is the disturbance).
    g : callable
        g(x) -> array of j chain gains.
    n : int
        Number of states.
    j : int, optional
        Number of chained states (default n).
    x0 : array_like, optional
        Initial state (default zeros).
    
    Examples
    --------
    >>> plant = fc.ChainedPlant(lambda x, d: [0.0, -0.4 * x[1] + d], lambda x: [1.0, 1.0], n=2)
    """
    name: typing.ClassVar[str] = 'chained'
    def __init__(self, f: typing.Any, g: typing.Any, n: typing.SupportsInt | typing.SupportsIndex, j: typing.SupportsInt | typing.SupportsIndex | None = None, x0: typing.Any = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def deriv(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Right-hand side dx/dt of the plant ODE.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def friction_force(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Friction force (or torque) opposing the motion at this state.
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        float
        """
    def initial_state(self) -> typing.Any:
        """
        Initial state from the parameters (friction states start at zero).
        
        Returns
        -------
        ndarray, shape (nx,)
        """
    def jacobian(self, x: typing.Any, u: typing.SupportsFloat | typing.SupportsIndex = 0.0, d: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        Jacobian d(dx/dt)/dx (analytic; central differences for ChainedPlant).
        
        Parameters
        ----------
        x : array_like, shape (nx,)
            Plant state (chained states first, then the friction model's internal states).
        u : float, default 0
            Control input.
        d : float, default 0
            Disturbance, where the chapter puts it (load torque, tau_l, tau_d).
        
        Returns
        -------
        ndarray, shape (nx, nx)
        """
    def nominal_gains(self) -> typing.Any:
        """
        The g_i of eq. (7) at nominal parameters (x_i' = f_i + g_i x_{i+1}; the last multiplies u).
        
        Returns
        -------
        ndarray, shape (n_chain,)
        """
    @property
    def f(self) -> typing.Any:
        """
        Drift terms f(x, d).
        """
    @property
    def g(self) -> typing.Any:
        """
        Chain gains g(x).
        """
    @property
    def n_chain(self) -> typing.Any:
        """
        Number of chained states x_1..x_j a controller measures (eq. 7's j).
        """
    @property
    def nx(self) -> typing.Any:
        """
        Number of states (chained states plus friction states).
        """
class IntegrationError(RuntimeError):
    """
    An integration failed; the message names the time, the solver flag and what it means.
    """
class Cascade:
    """
    Recursive IHOSMC cascade (Fig. 1) with one reduced-order uncertainty observer per loop.
    
    Loop i regulates the chained state y_i to r_i with eq. (17) (inverse nominal gain):
    
        u_i = -(1/g_i) [eta_i - ff_i dr_i + delta1_i e_i + delta2_i sigma_i],  sigma_i' = sign(e_i)|e_i|^(1/p_i)
    
    and its output is the reference of loop i+1; the last loop drives the (saturated) actuator. The observer eq. (16) estimates eta_i with the first-order lag 1/lambda_i.
    
    Parameters
    ----------
    n_loops : int, optional
        1, 2 or 3; by default the length of any list-valued gain, else 2. A scalar per-loop gain applies to every loop.
    delta1 : array_like, default [25.0,10.0]
        proportional gain per loop, > delta2; allowed (0, inf).
    delta2 : array_like, default [2.3,1.0]
        gain on the integral of sig(e, 1/p) per loop; allowed (0, inf).
    lambda : array_like, default [5.0,5.0] [1/s]
        observer bandwidth per loop, below the dominant open-loop frequency; allowed (0, inf).
    g : array_like, default [1.0,1.0]
        nominal input gain per loop, nonzero; allowed (-inf, inf).
    p : array_like, default [2.0,2.0]
        integrand exponent is 1/p, per loop; allowed (1, inf).
    ff : array_like, default [1.0,0.0]
        reference-derivative feed-forward weight per loop; allowed [0, 1].
    u_min : float, default -float('inf') [input unit]
        actuator lower limit; -inf: none; allowed [-inf, inf).
    u_max : float, default float('inf') [input unit]
        actuator upper limit, > u_min; inf: none; allowed (-inf, inf].
    observer : bool, default True
        use the uncertainty observer of eq. (16); allowed [0, 1].
    anti_windup : bool, default True
        freeze integrals that would wind up while saturated; allowed [0, 1].
    implicit : bool, default False
        sampled form: implicit Euler step of the integrals' Hoelder term; allowed [0, 1].
    
    Examples
    --------
    >>> c = Cascade(delta1=[25, 10], delta2=[2.3, 1], u_min=-10, u_max=10)
    >>> c.reset([0.0, 0.0], 0.0)
    >>> u = c.step([0.01, 0.0], 0.0, dt=1e-3)
    """
    def __init__(self, n_loops: typing.Any = None, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def details(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, per controller, references, errors, observer estimates, saturation).
        """
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.
        
        Parameters
        ----------
        t : float
            Time [s] (switching depends on it).
        xc : array_like, shape (nc,)
            Controller state.
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its time derivative.
        
        Returns
        -------
        u : float
        dxc : numpy.ndarray, shape (nc,)
        """
    def initial_state(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.typing.NDArray[numpy.float64]:
        """
        Controller state to start the continuous form from (integrals 0, observers at eta = 0).
        """
    def match_output(self, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex, u_target: typing.SupportsFloat | typing.SupportsIndex) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is ``u_target`` where the controller can do so.
        """
    def reset(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Sampled form: restart at time 0 from measurement y0 and reference r0.
        """
    def step(self, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, *, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.
        
        Parameters
        ----------
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its derivative.
        dt : float, keyword-only
            Sample period [s].
        """
    @property
    def anti_windup(self) -> typing.Any:
        """
        freeze integrals that would wind up while saturated
        """
    @property
    def delta1(self) -> typing.Any:
        """
        proportional gain per loop, > delta2
        """
    @property
    def delta2(self) -> typing.Any:
        """
        gain on the integral of sig(e, 1/p) per loop
        """
    @property
    def ff(self) -> typing.Any:
        """
        reference-derivative feed-forward weight per loop
        """
    @property
    def g(self) -> typing.Any:
        """
        nominal input gain per loop, nonzero
        """
    @property
    def implicit(self) -> typing.Any:
        """
        sampled form: implicit Euler step of the integrals' Hoelder term
        """
    @property
    def lambda_(self) -> typing.Any:
        """
        observer bandwidth per loop, below the dominant open-loop frequency [1/s]
        """
    @property
    def last_output(self) -> dict:
        """
        Sampled form: everything the last step() computed, as a dict.
        """
    @property
    def n_loops(self) -> int:
        """
        Number of loops of the cascade.
        """
    @property
    def nc(self) -> int:
        """
        Number of controller states in the continuous form.
        """
    @property
    def ny(self) -> int:
        """
        Number of measured chained states y = (x_1, ..., x_ny).
        """
    @property
    def observer(self) -> typing.Any:
        """
        use the uncertainty observer of eq. (16)
        """
    @property
    def p(self) -> typing.Any:
        """
        integrand exponent is 1/p, per loop
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sampled form: the controller state.
        """
    @property
    def time(self) -> float:
        """
        Sampled form: time counted since reset() [s].
        """
    @property
    def u_max(self) -> typing.Any:
        """
        actuator upper limit, > u_min; inf: none [input unit]
        """
    @property
    def u_min(self) -> typing.Any:
        """
        actuator lower limit; -inf: none [input unit]
        """
class NullController:
    """
    The controller that outputs u = 0 (control off), e.g. before a Switcher turns control on.
    
    Parameters
    ----------
    n : int, default 2
        Number of measured states (1, 2 or 3), to match the controller that takes over.
    """
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex = 2) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def details(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, per controller, references, errors, observer estimates, saturation).
        """
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.
        
        Parameters
        ----------
        t : float
            Time [s] (switching depends on it).
        xc : array_like, shape (nc,)
            Controller state.
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its time derivative.
        
        Returns
        -------
        u : float
        dxc : numpy.ndarray, shape (nc,)
        """
    def initial_state(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.typing.NDArray[numpy.float64]:
        """
        Controller state to start the continuous form from (integrals 0, observers at eta = 0).
        """
    def match_output(self, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex, u_target: typing.SupportsFloat | typing.SupportsIndex) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is ``u_target`` where the controller can do so.
        """
    def reset(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Sampled form: restart at time 0 from measurement y0 and reference r0.
        """
    def step(self, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, *, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.
        
        Parameters
        ----------
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its derivative.
        dt : float, keyword-only
            Sample period [s].
        """
    @property
    def last_output(self) -> dict:
        """
        Sampled form: everything the last step() computed, as a dict.
        """
    @property
    def nc(self) -> int:
        """
        Number of controller states in the continuous form.
        """
    @property
    def ny(self) -> int:
        """
        Number of measured chained states y = (x_1, ..., x_ny).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sampled form: the controller state.
        """
    @property
    def time(self) -> float:
        """
        Sampled form: time counted since reset() [s].
        """
class Twisting:
    """
    Twisting controller u = -r1 sign(e) - r2 sign(de/dt), e = y_0 - r, de/dt = y_1 - dr.
    
    Memoryless second-order sliding mode; the chapter's baseline before IHOSMC (section 4.2).
    
    Parameters
    ----------
    r1 : float, default 2.0 [input unit]
        gain on sign(e), > r2; allowed (0, inf).
    r2 : float, default 1.0 [input unit]
        gain on sign(de/dt); allowed (0, inf).
    u_min : float, default -float('inf') [input unit]
        actuator lower limit; -inf: none; allowed [-inf, inf).
    u_max : float, default float('inf') [input unit]
        actuator upper limit, > u_min; inf: none; allowed (-inf, inf].
    g : float, default 1.0 [1/input unit]
        nominal input gain of the error's second derivative (implicit form); allowed (0, inf).
    implicit : bool, default False
        sampled form: solve the set-valued sign implicitly each sample (no numerical chattering); allowed [0, 1].
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def details(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, per controller, references, errors, observer estimates, saturation).
        """
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.
        
        Parameters
        ----------
        t : float
            Time [s] (switching depends on it).
        xc : array_like, shape (nc,)
            Controller state.
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its time derivative.
        
        Returns
        -------
        u : float
        dxc : numpy.ndarray, shape (nc,)
        """
    def initial_state(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.typing.NDArray[numpy.float64]:
        """
        Controller state to start the continuous form from (integrals 0, observers at eta = 0).
        """
    def match_output(self, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex, u_target: typing.SupportsFloat | typing.SupportsIndex) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is ``u_target`` where the controller can do so.
        """
    def reset(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Sampled form: restart at time 0 from measurement y0 and reference r0.
        """
    def step(self, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, *, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.
        
        Parameters
        ----------
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its derivative.
        dt : float, keyword-only
            Sample period [s].
        """
    @property
    def g(self) -> typing.Any:
        """
        nominal input gain of the error's second derivative (implicit form) [1/input unit]
        """
    @property
    def implicit(self) -> typing.Any:
        """
        sampled form: solve the set-valued sign implicitly each sample (no numerical chattering)
        """
    @property
    def last_output(self) -> dict:
        """
        Sampled form: everything the last step() computed, as a dict.
        """
    @property
    def nc(self) -> int:
        """
        Number of controller states in the continuous form.
        """
    @property
    def ny(self) -> int:
        """
        Number of measured chained states y = (x_1, ..., x_ny).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def r1(self) -> typing.Any:
        """
        gain on sign(e), > r2 [input unit]
        """
    @property
    def r2(self) -> typing.Any:
        """
        gain on sign(de/dt) [input unit]
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sampled form: the controller state.
        """
    @property
    def time(self) -> float:
        """
        Sampled form: time counted since reset() [s].
        """
    @property
    def u_max(self) -> typing.Any:
        """
        actuator upper limit, > u_min; inf: none [input unit]
        """
    @property
    def u_min(self) -> typing.Any:
        """
        actuator lower limit; -inf: none [input unit]
        """
class SuperTwisting:
    """
    Super-twisting controller on s = de/dt + c e:  u = -k1 |s|^(1/2) sign(s) + v,  v' = -k2 sign(s), with saturation and conditional-integration anti-windup.
    
    Parameters
    ----------
    c : float, default 1.0 [1/s]
        slope of the sliding variable s = de/dt + c e; allowed (0, inf).
    k1 : float, default 3.0
        gain on |s|^(1/2) sign(s); allowed (0, inf).
    k2 : float, default 2.0
        integral gain on sign(s); allowed (0, inf).
    u_min : float, default -float('inf') [input unit]
        actuator lower limit; -inf: none; allowed [-inf, inf).
    u_max : float, default float('inf') [input unit]
        actuator upper limit, > u_min; inf: none; allowed (-inf, inf].
    anti_windup : bool, default True
        freeze the integral while saturated and winding up; allowed [0, 1].
    g : float, default 1.0 [1/input unit]
        nominal input gain of the sliding variable's derivative (implicit form); allowed (0, inf).
    implicit : bool, default False
        sampled form: solve the set-valued sign implicitly each sample (no numerical chattering); allowed [0, 1].
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def details(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, per controller, references, errors, observer estimates, saturation).
        """
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.
        
        Parameters
        ----------
        t : float
            Time [s] (switching depends on it).
        xc : array_like, shape (nc,)
            Controller state.
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its time derivative.
        
        Returns
        -------
        u : float
        dxc : numpy.ndarray, shape (nc,)
        """
    def initial_state(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.typing.NDArray[numpy.float64]:
        """
        Controller state to start the continuous form from (integrals 0, observers at eta = 0).
        """
    def match_output(self, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex, u_target: typing.SupportsFloat | typing.SupportsIndex) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is ``u_target`` where the controller can do so.
        """
    def reset(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Sampled form: restart at time 0 from measurement y0 and reference r0.
        """
    def step(self, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, *, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.
        
        Parameters
        ----------
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its derivative.
        dt : float, keyword-only
            Sample period [s].
        """
    @property
    def anti_windup(self) -> typing.Any:
        """
        freeze the integral while saturated and winding up
        """
    @property
    def c(self) -> typing.Any:
        """
        slope of the sliding variable s = de/dt + c e [1/s]
        """
    @property
    def g(self) -> typing.Any:
        """
        nominal input gain of the sliding variable's derivative (implicit form) [1/input unit]
        """
    @property
    def implicit(self) -> typing.Any:
        """
        sampled form: solve the set-valued sign implicitly each sample (no numerical chattering)
        """
    @property
    def k1(self) -> typing.Any:
        """
        gain on |s|^(1/2) sign(s)
        """
    @property
    def k2(self) -> typing.Any:
        """
        integral gain on sign(s)
        """
    @property
    def last_output(self) -> dict:
        """
        Sampled form: everything the last step() computed, as a dict.
        """
    @property
    def nc(self) -> int:
        """
        Number of controller states in the continuous form.
        """
    @property
    def ny(self) -> int:
        """
        Number of measured chained states y = (x_1, ..., x_ny).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sampled form: the controller state.
        """
    @property
    def time(self) -> float:
        """
        Sampled form: time counted since reset() [s].
        """
    @property
    def u_max(self) -> typing.Any:
        """
        actuator upper limit, > u_min; inf: none [input unit]
        """
    @property
    def u_min(self) -> typing.Any:
        """
        actuator lower limit; -inf: none [input unit]
        """
class Pid:
    """
    PID controller u = -(kp e + ki int(e) + kd de/dt), the derivative from the measured y_1 - dr, with saturation and conditional-integration anti-windup.
    
    Parameters
    ----------
    kp : float, default 25.0
        proportional gain; allowed [0, inf).
    ki : float, default 10.0 [1/s]
        integral gain; allowed [0, inf).
    kd : float, default 10.0 [s]
        derivative gain (on the measured y_1 - dr); allowed [0, inf).
    u_min : float, default -float('inf') [input unit]
        actuator lower limit; -inf: none; allowed [-inf, inf).
    u_max : float, default float('inf') [input unit]
        actuator upper limit, > u_min; inf: none; allowed (-inf, inf].
    anti_windup : bool, default True
        freeze the integral while saturated and winding up; allowed [0, 1].
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def details(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, per controller, references, errors, observer estimates, saturation).
        """
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.
        
        Parameters
        ----------
        t : float
            Time [s] (switching depends on it).
        xc : array_like, shape (nc,)
            Controller state.
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its time derivative.
        
        Returns
        -------
        u : float
        dxc : numpy.ndarray, shape (nc,)
        """
    def initial_state(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.typing.NDArray[numpy.float64]:
        """
        Controller state to start the continuous form from (integrals 0, observers at eta = 0).
        """
    def match_output(self, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex, u_target: typing.SupportsFloat | typing.SupportsIndex) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is ``u_target`` where the controller can do so.
        """
    def reset(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Sampled form: restart at time 0 from measurement y0 and reference r0.
        """
    def step(self, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, *, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.
        
        Parameters
        ----------
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its derivative.
        dt : float, keyword-only
            Sample period [s].
        """
    @property
    def anti_windup(self) -> typing.Any:
        """
        freeze the integral while saturated and winding up
        """
    @property
    def kd(self) -> typing.Any:
        """
        derivative gain (on the measured y_1 - dr) [s]
        """
    @property
    def ki(self) -> typing.Any:
        """
        integral gain [1/s]
        """
    @property
    def kp(self) -> typing.Any:
        """
        proportional gain
        """
    @property
    def last_output(self) -> dict:
        """
        Sampled form: everything the last step() computed, as a dict.
        """
    @property
    def nc(self) -> int:
        """
        Number of controller states in the continuous form.
        """
    @property
    def ny(self) -> int:
        """
        Number of measured chained states y = (x_1, ..., x_ny).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sampled form: the controller state.
        """
    @property
    def time(self) -> float:
        """
        Sampled form: time counted since reset() [s].
        """
    @property
    def u_max(self) -> typing.Any:
        """
        actuator upper limit, > u_min; inf: none [input unit]
        """
    @property
    def u_min(self) -> typing.Any:
        """
        actuator lower limit; -inf: none [input unit]
        """
class Switcher:
    """
    Hands control from ``first`` to ``second`` at ``t_switch`` (the chapter switches on at t = 50, 15, 100).
    
    With ``bumpless`` the second controller's integral states are set at the switch so that u is continuous (possible when it has integral states: Cascade, Pid, SuperTwisting). In the continuous form stop the integrator at ``switch_time`` and call :meth:`on_switch`; the sampled form switches by itself.
    
    Parameters
    ----------
    first, second : controller
        Supported pairs: NullController(n) -> Cascade with n loops; Twisting, SuperTwisting or Pid -> 2-loop Cascade; NullController(2) -> Twisting, SuperTwisting or Pid.
    t_switch : float, default 50.0 [s]
        time at which the second controller takes over; allowed [0, inf).
    bumpless : bool, default True
        initialise the second controller so that u is continuous; allowed [0, 1].
    """
    def __init__(self, first: typing.Any, second: typing.Any, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def details(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, per controller, references, errors, observer estimates, saturation).
        """
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.
        
        Parameters
        ----------
        t : float
            Time [s] (switching depends on it).
        xc : array_like, shape (nc,)
            Controller state.
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its time derivative.
        
        Returns
        -------
        u : float
        dxc : numpy.ndarray, shape (nc,)
        """
    def initial_state(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.typing.NDArray[numpy.float64]:
        """
        Controller state to start the continuous form from (integrals 0, observers at eta = 0).
        """
    def match_output(self, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex, u_target: typing.SupportsFloat | typing.SupportsIndex) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is ``u_target`` where the controller can do so.
        """
    def on_switch(self, t: typing.SupportsFloat | typing.SupportsIndex, xc: typing.Any, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[bool, numpy.typing.NDArray[numpy.float64]]:
        """
        Continuous form, at t = switch_time: returns ``(bumpless, xc)`` with the second controller started.
        """
    def reset(self, y0: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Sampled form: restart at time 0 from measurement y0 and reference r0.
        """
    def step(self, y: typing.Any, r: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, *, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.
        
        Parameters
        ----------
        y : array_like, shape (ny,)
            Measured chained states.
        r, dr : float
            Reference and its derivative.
        dt : float, keyword-only
            Sample period [s].
        """
    @property
    def bumpless(self) -> typing.Any:
        """
        initialise the second controller so that u is continuous
        """
    @property
    def last_output(self) -> dict:
        """
        Sampled form: everything the last step() computed, as a dict.
        """
    @property
    def last_switch_bumpless(self) -> bool:
        """
        Sampled form: whether the hand-over kept u continuous.
        """
    @property
    def nc(self) -> int:
        """
        Number of controller states in the continuous form.
        """
    @property
    def ny(self) -> int:
        """
        Number of measured chained states y = (x_1, ..., x_ny).
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sampled form: the controller state.
        """
    @property
    def switch_time(self) -> float:
        """
        The time the simulator must stop at and call on_switch() [s].
        """
    @property
    def switched(self) -> bool:
        """
        Sampled form: whether the second controller has taken over.
        """
    @property
    def t_switch(self) -> typing.Any:
        """
        time at which the second controller takes over [s]
        """
    @property
    def time(self) -> float:
        """
        Sampled form: time counted since reset() [s].
        """
class SolverError(IntegrationError):
    pass
class Differentiator:
    """
    Levant's robust exact differentiator of arbitrary order (Levant 2003), with the filtering version of
    Levant (2018) and the discrete form with Taylor terms (Livne and Levant 2014). It estimates f, f', ...,
    f^(order) of a sampled signal whose derivative of order `order + 1` is bounded by L.
    
    Parameters
    ----------
    order : int, default 1
        derivatives estimated (nd); allowed [1, 7].
    filter : int, default 0
        filtering order nf (0: classical differentiator); order + filter <= 7; allowed [0, 6].
    L : float, default 1.0 [signal unit / s^(order+1)]
        bound of the (order+1)-th derivative of the signal; allowed (0, inf).
    taylor : bool, default True
        discrete form with the Taylor terms (exact on polynomials of degree order); allowed [0, 1].
    
    Notes
    -----
    ``run(t, f)`` differentiates a whole record; ``reset``/``step`` run it sample by sample as
    firmware would; ``deriv`` is the continuous form for your own ODE solver. See docs/control.md.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def deriv(self, c: typing.Any, f: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        Continuous form: dc/dt of the chain c (as ``state``) for the measured value f (discontinuous: integrate with a fixed small step, or sampled).
        """
    def reset(self, f0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Starts on the value f0, derivative estimates 0, filters at rest.
        """
    def reset_to(self, derivs: typing.Any) -> None:
        """
        Starts on given estimates [f, f', ..., f^(order)], filters at rest.
        """
    def run(self, t: typing.Any, f: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Differentiates a record: column i of the result is the estimate of f^(i) at each sample time
        (from the samples before it), starting on f[0] with derivatives 0. The object itself is not changed.
        """
    def step(self, f: typing.SupportsFloat | typing.SupportsIndex, tau: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Takes the sample f (of the current time) and advances the estimates by tau to the next sample time.
        """
    @property
    def L(self) -> typing.Any:
        """
        bound of the (order+1)-th derivative of the signal [signal unit / s^(order+1)]
        """
    @property
    def coefficients(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The non-recursive coefficients lambda~_0 .. lambda~_n (n = order + filter).
        """
    @property
    def estimates(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        [f, f', ..., f^(order)] estimated for the current sample time.
        """
    @property
    def filter(self) -> typing.Any:
        """
        filtering order nf (0: classical differentiator); order + filter <= 7 [-]
        """
    @property
    def order(self) -> typing.Any:
        """
        derivatives estimated (nd) [-]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def size(self) -> int:
        """
        Number of states, order + filter + 1.
        """
    @property
    def state(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The whole chain [w_1 .. w_filter, z_0 .. z_order].
        """
    @property
    def taylor(self) -> typing.Any:
        """
        discrete form with the Taylor terms (exact on polynomials of degree order) []
        """
class Sensor:
    """
    What a sensor reports of a true signal each sample: Gaussian white noise (seeded), rounding to whole
    counts, and a transport delay of whole samples (in that order).
    
    Parameters
    ----------
    quantize : bool, default False
        round the measurement to whole counts; allowed [0, 1].
    counts_per_unit : float, default 1.0 [counts / unit]
        quantiser resolution (used when quantize is on); allowed (0, inf).
    noise_sd : float, default 0.0 [unit]
        standard deviation of the additive Gaussian white noise; allowed [0, inf).
    delay : int, default 0 [samples]
        transport delay in whole samples; allowed [0, 64].
    seed : int, default 1
        seed of the noise generator (an integer); allowed [0, inf).
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def measure(self, y: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        The readings of a sampled true signal y (one per sample), the delay line starting full of y[0]'s reading. The object itself is not changed (each call starts the noise stream from its seed).
        """
    @property
    def counts_per_unit(self) -> typing.Any:
        """
        quantiser resolution (used when quantize is on) [counts / unit]
        """
    @property
    def delay(self) -> typing.Any:
        """
        transport delay in whole samples [samples]
        """
    @property
    def noise_sd(self) -> typing.Any:
        """
        standard deviation of the additive Gaussian white noise [unit]
        """
    @property
    def params(self) -> dict:
        """
        All parameters as a dict.
        """
    @property
    def quantize(self) -> typing.Any:
        """
        round the measurement to whole counts []
        """
    @property
    def seed(self) -> typing.Any:
        """
        seed of the noise generator (an integer) [-]
        """
def _check_run_options(description: str, options: str, grid_keys: collections.abc.Sequence[str], draw_keys: collections.abc.Sequence[str]) -> None:
    ...
def _describe(name_or_desc: str, is_desc: bool = False) -> str:
    ...
def _description_directory(arg0: str) -> str:
    ...
def _metric_names() -> list[str]:
    ...
def _normalize(arg0: str) -> str:
    ...
def _parse_grid(key: str, text: str) -> list[float]:
    ...
def _parse_spec(arg0: str) -> None:
    ...
def _parts() -> dict:
    ...
def _preset(arg0: str) -> str:
    ...
def _read_trace_csv(arg0: str) -> tuple[list[str], dict]:
    ...
def _resolve_table_files(arg0: str, arg1: str) -> str:
    ...
def _rhs_seconds(name_or_desc: str, is_desc: bool, overrides: str, n: typing.SupportsInt | typing.SupportsIndex = 1000000, options_json: str = '{}') -> float:
    ...
def _run(name_or_desc: str, is_desc: bool, overrides: str, options_json: str, progress: typing.Any = None, plant: typing.Any = None) -> tuple[dict, str, float]:
    ...
def _scenario_names() -> list[str]:
    ...
def _signal(section: str, t: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], list[float]]:
    ...
def _spec_holds(arg0: str, arg1: str) -> bool:
    ...
def _sweep_expand(description: str, spec: str) -> str:
    ...
def _sweep_run(description: str, rows: str, options: str, jobs: typing.SupportsInt | typing.SupportsIndex, progress: typing.Any = None) -> tuple[str, bool, int]:
    ...
def _with_values(arg0: str, arg1: str) -> str:
    ...
def _write_text(arg0: str, arg1: str) -> None:
    ...
def _write_trace(path: str, names: collections.abc.Sequence[str], columns: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64]], sidecar_text: str, with_sidecar: bool) -> None:
    ...
def integrate(plant: typing.Any, x0: typing.Any, t: typing.Any, u: typing.Any = 0.0, d: typing.Any = 0.0, method: str = 'cvode', rtol: typing.Any = None, atol: typing.Any = None, max_step: typing.Any = None, max_steps: typing.Any = None, lmm: typing.Any = None, jacobian: typing.Any = None, init_step: typing.Any = None, kernels: typing.Any = None, jac_eval_frequency: typing.Any = None) -> tuple:
    """
    Integrate a plant's open-loop ODE x' = deriv(x, u, d) over the output times t.
    
    Parameters
    ----------
    plant : InductionMotor, CoulombMass, Pendulum, Maglev or ChainedPlant
        The plant.
    x0 : array_like, shape (nx,) or None
        Initial state; None takes plant.initial_state().
    t : array_like, shape (nt,)
        Strictly increasing output times; t[0] is the start time.
    u, d : float, array_like of shape (nt,), or callable, default 0
        Input and disturbance: a constant, samples aligned with t (linearly interpolated), or a
        callable f(t, x) -> float (called from the solver, so slower).
    method : {'cvode', 'dop853', 'dopri5', 'rodas4', 'rk4'}, default 'cvode'
        CVODE (variable step, BDF or Adams with dense Newton), DOP853 or DOPRI5 (adaptive explicit
        order 8 or 5 with dense output, for non-stiff plants; a stiff one stops with "became stiff"),
        RODAS (the Rosenbrock method of order 4, L-stable, for stiff plants; one LU a step, no Newton
        iteration) or classical fixed-step RK4.
    rtol : float or None, default None (1e-6)
        The adaptive methods' relative tolerance, in [0, 1). Refused with 'rk4'.
    atol : float, array_like of shape (nx,) or None, default None (1e-9)
        The adaptive methods' absolute tolerance, a number > 0 or one per state. Refused with 'rk4'.
    max_step : float or None, default None
        CVODE, DOP853, DOPRI5, RODAS: largest step (None or inf: unbounded). RK4: each output interval is
        split into equal steps no longer than max_step (None or inf: one step per interval). A number > 0.
    max_steps : int or None, default None (100000)
        CVODE, DOP853, DOPRI5, RODAS: internal steps allowed between two output times (>= 1). Refused with 'rk4'.
    lmm : {'bdf', 'adams'} or None, default None ('bdf')
        CVODE's linear multistep method. CVODE only.
    jacobian : {'auto', 'analytic', 'dq'} or None, default None ('auto')
        The plant's analytic Jacobian, or difference quotients (CVODE's own; for RODAS forward
        differences of the right-hand side). 'auto' uses the analytic one unless u or d is a callable
        (which may depend on x). A ChainedPlant has none: 'auto' takes its central differences of f
        and g (stats jacobian 'central-difference', 2 nx calls each in jac_rhs_evals), 'analytic' is
        refused. CVODE and RODAS only. 'analytic' with a callable that reads x leaves
        du/dx out of J: CVODE's Newton iteration then only converges more slowly, but RODAS builds J
        into its steps and its error estimate, and loses accuracy without a sign; keep 'auto' there.
    init_step : float or None, default None
        The first step (also after a restart of a friction model's modes), > 0; None lets the solver
        estimate it (CVODE's own estimate, Hairer's for DOP853, DOPRI5 and RODAS). Refused with 'rk4'.
    kernels : {'eigen', 'sundials'} or None, default None ('eigen')
        CVODE's vector arithmetic and dense LU: Eigen code compiled with frictionctl, or the linked
        SUNDIALS library's own (same equations; differs by rounding, slower with Debian's build).
        CVODE only.
    jac_eval_frequency : int or None, default None (10)
        CVODE: the most steps a Jacobian is reused for (CVODE's default is 51). It is re-evaluated
        only when the Newton matrix is set up (at most 20 steps apart, or after a failure). CVODE only.
    
    An option the chosen method does not use is refused with a ValueError naming it, not ignored.
    
    Returns
    -------
    t : ndarray, shape (nt,)
    x : ndarray, shape (nt, nx)
        States at the output times.
    stats : dict
        Solver statistics: steps, rhs_evals, lin_rhs_evals (RHS calls for difference-quotient
        Jacobians), total_rhs_evals, jac_evals, lin_setups, err_test_fails, nonlin_iters,
        nonlin_conv_fails, last_step, last_order, method, jacobian, and for a ChainedPlant
        jac_rhs_evals (DOP853, DOPRI5: method, steps, accepted, rejected, rhs_evals, total_rhs_evals;
        RODAS adds jac_evals, decompositions, jacobian and jac_rhs_evals, the calls of its difference
        or central-difference Jacobian, with total_rhs_evals = rhs_evals + jac_rhs_evals); with a Gms friction model also friction_mode_switches (its element modes
        switch at CVODE's roots, or after every step of the other methods);
        and settings: the options the run used (None where the solver chose: max_step unbounded,
        init_step estimated).
    
    Raises
    ------
    IntegrationError
        The solver failed; the message names the time, the solver's status (CVODE's flag) and what it
        means.
    ValueError
        Bad arguments (the message names the option).
    """
def metrics(t: typing.Any, e: typing.Any, u: typing.Any, saturated: typing.Any = None, t0: typing.SupportsFloat | typing.SupportsIndex = ..., t1: typing.SupportsFloat | typing.SupportsIndex = ...) -> dict:
    """
    Closed-loop metrics of an error e(t) and input u(t) over the window [t0, t1].
    
    Parameters
    ----------
    t, e, u : array_like
        Sample times (non-decreasing), tracking error and control input, of equal length; every sample
        finite, inside the window or not.
    saturated : array_like of bool, optional
        Where the input was at a limit (for the saturated fraction).
    t0, t1 : float
        Window, t0 < t1, holding at least one sample; samples outside it are ignored.
    
    Returns
    -------
    dict
        iae, ise, itae (trapezoidal integrals), rms_error, max_abs_error, chattering (total variation
        of u per unit time), control_energy (integral of u^2), saturated_fraction, and the window
        actually covered.
    
    Raises
    ------
    ValueError
        A window that is not t0 < t1 or holds no sample, a t that decreases, or a value that is not
        finite (named by its index).
    """
__version__: str = '0.1.0'
sundials_version: str = '6.4.1'
