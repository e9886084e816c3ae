"""Compile a plan skeleton into a constraint network (paper §IV-B, Fig. 3).

The skeleton is replayed from the initial state. The state holds ground facts whose continuous
arguments are network variables. At each step:

1. every continuous parameter that a positive precondition atom reads from a fact in the state
   becomes *that fact's variable* (the pear's pose read by ``pick`` is the initial pose
   variable; the grasp chosen by ``pick`` is the one ``place`` reads from ``(holding ?d ?g)``);
2. every other continuous parameter is a fresh variable chosen by this step;
3. each constraint atom becomes a factor over those variables; a state-conditional constraint
   ``(forall (…) (imply FACT C))`` becomes one factor per fact in the state matching FACT;
4. the step's simple effects update the state (deletes, then adds).
"""

from __future__ import annotations

from ..errors import InputError
from ..language.syntax import (
    And,
    Atom,
    ConditionalConstraint,
    ConstraintAtom,
    Domain,
    Problem,
    effect_literals,
)
from ..planner.skeleton import Skeleton, SkeletonStep
from .graph import ConstraintNetwork, Factor, Variable

Fact = tuple[str, tuple[int | str, ...]]  # predicate, args (variable index or object name)


def _conjuncts(formula) -> list:
    if isinstance(formula, And):
        out = []
        for part in formula.parts:
            out.extend(_conjuncts(part))
        return out
    return [formula]


class _Compiler:
    def __init__(self, domain: Domain, problem: Problem):
        self.domain = domain
        self.problem = problem
        self.net = ConstraintNetwork()
        self.state: list[Fact] = []
        dims = {t.name: t.dimension for t in domain.continuous_types}
        beliefs = problem.continuous_belief()
        self.objects: dict[str, int] = {}
        for obj in problem.objects:
            ctype = next((t for t in obj.type if t in dims), None)
            if ctype is not None:
                self.objects[obj.name] = len(self.net.variables)
                self.net.variables.append(
                    Variable(
                        obj.name, ctype, dims[ctype], f"initial {obj.name}", beliefs.get(obj.name)
                    )
                )
        self.dims = dims
        init = list(problem.init)
        for cat in problem.categoricals():
            others = set(cat.facts) - {cat.most_likely}
            init = [a for a in init if a not in others] + [cat.most_likely]
        for atom in init:
            self.state.append((atom.predicate, tuple(self.objects.get(a, a) for a in atom.args)))

    def _resolve(self, term: str, env: dict[str, int | str]) -> int | str:
        if term.startswith("?"):
            return env[term]
        return self.objects.get(term, term)

    def _fresh_name(self, param: str, k: int) -> str:
        """``param`` followed by the step (``q3``), with a dash where the parameter ends in a
        digit (``q2-13``: not ``q213``, which step 21's ``?q`` would also be), unique."""
        name = f"{param}-{k}" if param[-1:].isdigit() else f"{param}{k}"
        taken = {v.name for v in self.net.variables}
        suffix = 1
        while name in taken:
            suffix += 1
            name = f"{param}{k}.{suffix}"
        return name

    def step(self, k: int, step: SkeletonStep) -> None:
        action = step.action
        env: dict[str, int | str] = dict(step.symbolic)
        continuous = {p.name: p for p in step.continuous}
        # 1. read continuous parameters from the facts the preconditions name
        for atom in _conjuncts(action.precondition):
            if not isinstance(atom, Atom) or atom.predicate == "=":
                continue
            unbound = [a for a in atom.args if a in continuous and a not in env]
            if not unbound:
                continue
            match = self._match(atom, env, continuous)
            if match is None:
                raise InputError(
                    f"step {k} {step}: no fact in the replayed state matches precondition {atom}",
                    atom.loc,
                )
            for term, value in zip(atom.args, match[1]):
                if term in continuous and term not in env:
                    env[term] = value
        # 2. fresh variables for what the step chooses
        for name, param in continuous.items():
            if name not in env:
                ctype = param.type[0]
                env[name] = len(self.net.variables)
                self.net.variables.append(
                    Variable(
                        self._fresh_name(name[1:], k),
                        ctype,
                        self.dims[ctype],
                        f"step {k} {step} {name}",
                        step=k,
                    )
                )
        self.net.step_bindings.append({name: env[name] for name in continuous})
        # 3. factors
        for item in action.constraints:
            if isinstance(item, ConditionalConstraint):
                for bound in self._matches(item, env):
                    self._factor(item.constraint, bound, k)
            else:
                self._factor(item, env, k)
        # 4. effects
        adds, deletes = [], []
        for positive, a in effect_literals(action.effect):
            fact = (a.predicate, tuple(self._resolve(x, env) for x in a.args))
            (adds if positive else deletes).append(fact)
        self.state = [f for f in self.state if f not in deletes]
        self.state.extend(f for f in adds if f not in self.state)

    def _match(self, atom: Atom, env, continuous) -> Fact | None:
        for fact in self.state:
            if fact[0] != atom.predicate or len(fact[1]) != len(atom.args):
                continue
            ok = True
            for term, value in zip(atom.args, fact[1]):
                if term in continuous and term not in env:
                    ok = ok and isinstance(value, int)
                elif self._resolve(term, env) != value:
                    ok = False
            if ok:
                return fact
        return None

    def _matches(self, item: ConditionalConstraint, env):
        quantified = {v.name for v in item.variables}
        for fact in self.state:
            if fact[0] != item.condition.predicate or len(fact[1]) != len(item.condition.args):
                continue
            bound = dict(env)
            ok = True
            for term, value in zip(item.condition.args, fact[1]):
                if term in quantified and term not in bound:
                    bound[term] = value
                elif (bound[term] if term.startswith("?") else self._resolve(term, env)) != value:
                    ok = False
            if ok:
                yield bound

    def _factor(self, atom: ConstraintAtom, env, k: int) -> None:
        args = tuple(self._resolve(a, env) for a in atom.args)
        self.net.factors.append(Factor(atom.name, args, k, atom.loc))


def compile_network(domain: Domain, problem: Problem, skeleton: Skeleton) -> ConstraintNetwork:
    """The constraint network of ``skeleton`` (see the module docstring)."""
    compiler = _Compiler(domain, problem)
    for k, step in enumerate(skeleton.steps, start=1):
        compiler.step(k, step)
    used = {v for f in compiler.net.factors for v in f.variables}
    net = compiler.net
    # keep every variable a factor touches, plus the ones a step chose (they need values)
    keep = [i for i, v in enumerate(net.variables) if i in used or v.step > 0]
    remap = {old: new for new, old in enumerate(keep)}
    return ConstraintNetwork(
        [net.variables[i] for i in keep],
        [
            Factor(
                f.constraint,
                tuple(remap[a] if isinstance(a, int) else a for a in f.arguments),
                f.step,
                f.loc,
            )
            for f in net.factors
        ],
        [{p: remap[v] for p, v in b.items()} for b in net.step_bindings],
    )
