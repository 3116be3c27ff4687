; affctx's tabletop domain: what an arm can do with objects whose affordances were detected.
; Objects (`item`) carry the seven UMD affordances as facts (has-grasp ...), the class a class-aware detector
; gave them (is-knife ...), and where they are (on-table, in, on, held). Task props (`prop`: the peg, the string,
; the beans) are what the tool tasks act on. One arm, one object in the hand; one object per container or
; surface, as in the paper's trials (`empty` means nothing is in or on it).
; Any planner that reads typed STRIPS with negative preconditions, equality and existential goals can use it
; (Fast Downward does); affctx's built-in planner does.
(define (domain affordance)
  (:requirements :strips :typing :negative-preconditions :equality :disjunctive-preconditions
                 :existential-preconditions)
  (:types item prop - object)
  (:predicates
    ; the seven affordances (UMD's ids 1..7)
    (has-grasp ?o - item) (has-cut ?o - item) (has-scoop ?o - item) (has-contain ?o - item)
    (has-pound ?o - item) (has-support ?o - item) (has-wrap-grasp ?o - item)
    ; the class a class-aware detector gave (UMD's 17 categories, and the paper's plate)
    (is-bowl ?o - item) (is-cup ?o - item) (is-hammer ?o - item) (is-knife ?o - item) (is-ladle ?o - item)
    (is-mallet ?o - item) (is-mug ?o - item) (is-pot ?o - item) (is-saw ?o - item) (is-scissors ?o - item)
    (is-scoop ?o - item) (is-shears ?o - item) (is-shovel ?o - item) (is-spoon ?o - item)
    (is-tenderizer ?o - item) (is-trowel ?o - item) (is-turner ?o - item) (is-plate ?o - item)
    ; spatial relations and the hand
    (on-table ?o - item) (in ?o - item ?c - item) (on ?o - item ?s - item) (empty ?c - item)
    (held ?o - item) (hand-empty)
    ; task props and what was done to them, with which tool
    (is-peg ?p - prop) (is-string ?p - prop) (is-beans ?p - prop)
    (pounded ?p - prop ?t - item) (severed ?p - prop ?t - item) (scooped ?p - prop ?t - item))

  ; Picking needs a grasp region and a free object: nothing in or on it.
  (:action pick
    :parameters (?o - item)
    :precondition (and (has-grasp ?o) (on-table ?o) (hand-empty) (empty ?o))
    :effect (and (held ?o) (not (on-table ?o)) (not (hand-empty))))
  (:action pick-from
    :parameters (?o - item ?c - item)
    :precondition (and (has-grasp ?o) (in ?o ?c) (hand-empty) (empty ?o))
    :effect (and (held ?o) (not (in ?o ?c)) (empty ?c) (not (hand-empty))))
  (:action pick-off
    :parameters (?o - item ?s - item)
    :precondition (and (has-grasp ?o) (on ?o ?s) (hand-empty) (empty ?o))
    :effect (and (held ?o) (not (on ?o ?s)) (empty ?s) (not (hand-empty))))

  ; Placing needs the target's contain / support region, the target standing on the table, and nothing in or on it.
  (:action place-in
    :parameters (?o - item ?c - item)
    :precondition (and (held ?o) (has-contain ?c) (empty ?c) (on-table ?c) (not (= ?o ?c)))
    :effect (and (in ?o ?c) (not (empty ?c)) (not (held ?o)) (hand-empty)))
  (:action place-on
    :parameters (?o - item ?s - item)
    :precondition (and (held ?o) (has-support ?s) (empty ?s) (on-table ?s) (not (= ?o ?s)))
    :effect (and (on ?o ?s) (not (empty ?s)) (not (held ?o)) (hand-empty)))
  (:action put-down
    :parameters (?o - item)
    :precondition (held ?o)
    :effect (and (on-table ?o) (not (held ?o)) (hand-empty)))

  ; The tool tasks: the held tool's functional region on the prop.
  (:action pound-with
    :parameters (?t - item ?p - prop)
    :precondition (and (held ?t) (has-pound ?t) (is-peg ?p))
    :effect (pounded ?p ?t))
  (:action cut-with
    :parameters (?t - item ?p - prop)
    :precondition (and (held ?t) (has-cut ?t) (is-string ?p))
    :effect (severed ?p ?t))
  (:action scoop-with
    :parameters (?t - item ?p - prop)
    :precondition (and (held ?t) (has-scoop ?t) (is-beans ?p))
    :effect (scooped ?p ?t)))
