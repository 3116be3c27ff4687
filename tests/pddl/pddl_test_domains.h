// PDDL texts shared by the planner's tests: a typed tabletop domain (a static predicate, a type hierarchy),
// blocksworld (known optimal plan lengths), and a rooms domain with negative preconditions and equality.
#pragma once

#include <string>

namespace affctx::pddl::testing {

inline const std::string kTabletopDomain = R"(
; pick things up and put them into containers
(define (domain tabletop)
  (:requirements :strips :typing :negative-preconditions :equality :disjunctive-preconditions
                 :existential-preconditions :universal-preconditions)
  (:types item container - object
          tool - item
          bowl cup - container)
  (:predicates (on-table ?i - item) (in ?i - item ?c - container) (holding ?i - item) (hand-empty)
               (empty ?c - container) (graspable ?i - item))
  (:action pick
    :parameters (?i - item)
    :precondition (and (hand-empty) (on-table ?i) (graspable ?i))
    :effect (and (holding ?i) (not (hand-empty)) (not (on-table ?i))))
  (:action place-in
    :parameters (?i - item ?c - container)
    :precondition (and (holding ?i) (empty ?c))
    :effect (and (in ?i ?c) (hand-empty) (not (holding ?i)) (not (empty ?c))))
  (:action put-down
    :parameters (?i - item)
    :precondition (holding ?i)
    :effect (and (on-table ?i) (hand-empty) (not (holding ?i)))))
)";

// Three items (the fork cannot be grasped: a static fact), a bowl and a cup; `goal` is the goal formula.
inline std::string tabletop_problem(const std::string& goal) {
  return R"(
(define (problem tidy) (:domain tabletop)
  (:objects knife fork - tool apple - item bowl - bowl mug - cup)
  (:init (hand-empty) (on-table knife) (on-table fork) (on-table apple) (graspable knife) (graspable apple)
         (empty bowl) (empty mug))
  (:goal )" + goal + R"())
)";
}

inline const std::string kBlocksDomain = R"(
(define (domain blocksworld)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block) (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
)";

// The Sussman anomaly: C on A, goal A on B on C; the optimal plan has 6 steps.
inline const std::string kSussmanProblem = R"(
(define (problem sussman) (:domain blocksworld)
  (:objects a b c - block)
  (:init (clear c) (on c a) (ontable a) (clear b) (ontable b) (handempty))
  (:goal (and (on a b) (on b c))))
)";

// A tower a-b-c-d (a on top) to be reversed: every block moves once, so 8 steps are optimal.
inline const std::string kReverseTowerProblem = R"(
(define (problem reverse4) (:domain blocksworld)
  (:objects a b c d - block)
  (:init (clear a) (on a b) (on b c) (on c d) (ontable d) (handempty))
  (:goal (and (on d c) (on c b) (on b a))))
)";

inline const std::string kRoomsDomain = R"(
(define (domain rooms)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room)
  (:predicates (at ?r - room) (connected ?a ?b - room) (locked ?r - room) (has-key))
  (:action move :parameters (?from ?to - room)
    :precondition (and (at ?from) (connected ?from ?to) (not (locked ?to)) (not (= ?from ?to)))
    :effect (and (at ?to) (not (at ?from))))
  (:action unlock :parameters (?r - room)
    :precondition (and (has-key) (locked ?r))
    :effect (not (locked ?r))))
)";

// A corridor r1 - r2 - r3 (r2 locked, the key in hand) and r4 reachable from nowhere; every pair of rooms is
// connected both ways, each room to itself too so that equality has something to exclude.
inline std::string rooms_problem(const std::string& goal) {
  return R"(
(define (problem corridor) (:domain rooms)
  (:objects r1 r2 r3 r4 - room)
  (:init (at r1) (has-key) (locked r2)
         (connected r1 r2) (connected r2 r1) (connected r2 r3) (connected r3 r2)
         (connected r1 r1) (connected r2 r2) (connected r3 r3))
  (:goal )" + goal + R"())
)";
}

}  // namespace affctx::pddl::testing
