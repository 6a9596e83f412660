//! MuJoCo plants for ilnn-core (placeholder until the plant lands).
